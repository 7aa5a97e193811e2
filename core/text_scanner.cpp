#include "core/text_scanner.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace photic {

namespace {
bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
}  // namespace

std::string quoteToken(std::string_view token) {
  std::string out = "'";
  size_t n = 0;
  for (char c : token) {
    if (++n > 40) {
      out += "...";
      break;
    }
    unsigned char u = static_cast<unsigned char>(c);
    if (u < 32 || u >= 127) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "'";
}

TextScanner::TextScanner(std::string_view data, std::string file, char commentChar)
    : data_(data), file_(std::move(file)), comment_(commentChar) {}

void TextScanner::skipSpace() {
  while (pos_ < data_.size()) {
    char c = data_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (isSpace(c)) {
      ++pos_;
    } else if (comment_ != '\0' && c == comment_) {
      while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
}

bool TextScanner::moreOnLine() const {
  for (size_t p = pos_; p < data_.size(); ++p) {
    char c = data_[p];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') continue;
    return c != '\n' && !(comment_ != '\0' && c == comment_);
  }
  return false;
}

void appendUtf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

bool equalsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

bool TextScanner::atEnd() {
  skipSpace();
  return pos_ >= data_.size();
}

std::string_view TextScanner::tryToken() {
  skipSpace();
  size_t start = pos_;
  while (pos_ < data_.size() && !isSpace(data_[pos_]) &&
         !(comment_ != '\0' && data_[pos_] == comment_))
    ++pos_;
  tokenLine_ = line_;
  return data_.substr(start, pos_ - start);
}

std::string_view TextScanner::token(const char* what) {
  std::string_view t = tryToken();
  if (t.empty()) fail(std::string("expected ") + what + ", found end of file");
  return t;
}

double TextScanner::number(const char* what) {
  std::string_view t = token(what);
  std::string_view s = t;
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  double v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) {
    // Fortran-style exponents (1.0D+03) appear in some solver output.
    std::string fixed(s);
    for (char& c : fixed)
      if (c == 'd' || c == 'D') c = 'e';
    auto [p2, ec2] = std::from_chars(fixed.data(), fixed.data() + fixed.size(), v);
    if (ec2 != std::errc() || p2 != fixed.data() + fixed.size())
      fail(std::string("expected ") + what + " (a number), found " + quoteToken(t));
  }
  if (!std::isfinite(v)) fail(std::string("expected ") + what + " (a finite number), found " + quoteToken(t));
  return v;
}

int64_t TextScanner::integer(const char* what) {
  std::string_view t = token(what);
  std::string_view s = t;
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  int64_t v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc::result_out_of_range)
    fail(std::string("expected ") + what + ", found out-of-range integer " + quoteToken(t));
  if (ec != std::errc() || p != s.data() + s.size())
    fail(std::string("expected ") + what + " (an integer), found " + quoteToken(t));
  return v;
}

uint64_t TextScanner::count(const char* what, uint64_t maxValue) {
  int64_t v = integer(what);
  if (v < 0) fail(std::string("expected ") + what + " (a non-negative integer), found " + std::to_string(v));
  if (static_cast<uint64_t>(v) > maxValue)
    fail(std::string(what) + " " + std::to_string(v) + " exceeds the limit " + std::to_string(maxValue));
  return static_cast<uint64_t>(v);
}

void TextScanner::expectWord(std::string_view word) {
  std::string_view t = token(std::string(word).c_str());
  if (!equalsNoCase(t, word)) fail("expected '" + std::string(word) + "', found " + quoteToken(t));
}

std::string_view TextScanner::restOfLine() {
  size_t start = pos_;
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  std::string_view l = data_.substr(start, pos_ - start);
  if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
  tokenLine_ = line_;
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
  return l;
}

void TextScanner::skipLine() { restOfLine(); }

void TextScanner::seek(size_t offset) {
  // Recount lines up to the new position (rare: used to jump to appended data).
  if (offset < pos_) {
    pos_ = 0;
    line_ = 1;
  }
  for (; pos_ < offset && pos_ < data_.size(); ++pos_)
    if (data_[pos_] == '\n') ++line_;
}

void TextScanner::checkFits(uint64_t n, uint64_t minBytesEach, const char* what) const {
  if (minBytesEach != 0 && n > remaining() / minBytesEach)
    fail(std::to_string(n) + " " + what + " cannot fit in the " + std::to_string(remaining()) +
         " bytes left in the file (truncated file or wrong count)");
}

void TextScanner::fail(const std::string& message) const { throw InputError::atLine(file_, tokenLine_, message); }

void TextScanner::failAt(uint64_t line, const std::string& message) const {
  throw InputError::atLine(file_, line, message);
}

}  // namespace photic
