#include "core/json_lines.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/text_scanner.h"

namespace photic {

namespace {

using Json = nlohmann::json;

constexpr int kMaxDepth = 256;

bool isWordChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '+' || c == '-' || c == '.';
}

// Length of the UTF-8 sequence starting at s[i], or 0 when it is invalid (overlong forms,
// surrogates and code points above U+10FFFF included).
size_t utf8SequenceLength(std::string_view s, size_t i) {
  auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  unsigned char c = byte(i);
  if (c < 0x80) return 1;
  size_t n;
  uint32_t cp;
  if ((c & 0xE0) == 0xC0) {
    n = 2;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  static constexpr uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}


// Built by appending: GCC 12 warns falsely (-Wrestrict) on "'" + std::string(...).
std::string quoted(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '\'';
  out.append(text);
  out += '\'';
  return out;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& name, JsonSource& out)
      : s_(text), name_(name), out_(out) {}

  void parseDocument() {
    if (s_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // a UTF-8 byte order mark
    skipSpace();
    if (atEnd()) fail("expected a JSON value, found the end of the file");
    out_.lines[""] = line_;
    out_.value = parseValue("", 0);
    skipSpace();
    if (!atEnd()) fail("expected the end of the file after the top-level value, found " + describeHere());
  }

 private:
  struct Mark {
    size_t pos;
    uint64_t line;
    size_t lineStart;
  };

  bool atEnd() const { return pos_ >= s_.size(); }
  char peek() const { return atEnd() ? '\0' : s_[pos_]; }
  Mark mark() const { return {pos_, line_, lineStart_}; }

  [[noreturn]] void failAt(const Mark& m, const std::string& message) const {
    // Columns count characters, not bytes (UTF-8 continuation bytes are skipped).
    uint64_t column = 1;
    for (size_t i = m.lineStart; i < m.pos && i < s_.size(); ++i)
      if ((static_cast<unsigned char>(s_[i]) & 0xC0) != 0x80) ++column;
    throw InputError(name_ + ":" + std::to_string(m.line) + ":" + std::to_string(column) + ": " + message);
  }
  [[noreturn]] void fail(const std::string& message) const { failAt(mark(), message); }

  // What is at the read position, for "found ..." in messages.
  std::string describeHere() const {
    if (atEnd()) return "the end of the file";
    char c = s_[pos_];
    if (isWordChar(c)) {
      size_t end = pos_;
      while (end < s_.size() && end - pos_ < 24 && isWordChar(s_[end])) ++end;
      return quoted(s_.substr(pos_, end - pos_));
    }
    unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F) {
      char buf[16];
      std::snprintf(buf, sizeof buf, "U+%04X", u);
      return std::string("the control character ") + buf;  // also used inside strings
    }
    if (u >= 0x80) {
      size_t n = utf8SequenceLength(s_, pos_);
      if (n == 0) return "invalid UTF-8";
      return quoted(s_.substr(pos_, n));
    }
    return quoted(std::string_view(&s_[pos_], 1));
  }

  void skipSpace() {
    while (!atEnd()) {
      char c = s_[pos_];
      if (c == '\n') {
        ++pos_;
        ++line_;
        lineStart_ = pos_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++pos_;
      } else if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '/') {
        while (!atEnd() && s_[pos_] != '\n') ++pos_;
      } else if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '*') {
        fail("block comments /* ... */ are not supported; use // comments, which run to the end of the line");
      } else {
        break;
      }
    }
  }

  Json parseValue(const std::string& pointer, int depth) {
    if (depth > kMaxDepth) fail("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    char c = peek();
    if (c == '{') return parseObject(pointer, depth);
    if (c == '[') return parseArray(pointer, depth);
    if (c == '"') return parseString();
    if (c == '-' || (c >= '0' && c <= '9')) return parseNumber();
    for (auto [word, value] :
         {std::pair<std::string_view, Json>{"true", true}, std::pair<std::string_view, Json>{"false", false},
          std::pair<std::string_view, Json>{"null", nullptr}}) {
      if (s_.substr(pos_, word.size()) == word &&
          (pos_ + word.size() >= s_.size() || !isWordChar(s_[pos_ + word.size()]))) {
        pos_ += word.size();
        return value;
      }
    }
    std::string found = describeHere();
    if (found == "'NaN'" || found == "'Infinity'" || found == "'inf'" || found == "'nan'")
      fail("NaN and Infinity are not JSON numbers");
    if (c == '\'') fail("strings are written in double quotes, found '''");
    fail("expected a JSON value (object, array, string, number, true, false or null), found " + found);
  }

  Json parseObject(const std::string& pointer, int depth) {
    ++pos_;  // '{'
    Json object = Json::object();
    skipSpace();
    if (peek() == '}') {
      ++pos_;
      return object;
    }
    while (true) {
      skipSpace();
      if (peek() != '"') {
        if (peek() == '}' && !object.empty())
          fail("expected another key after ',', found '}' (a trailing comma)");
        if (peek() == '\'') fail("keys are written in double quotes, found '''");
        fail("expected a key in double quotes, found " + describeHere());
      }
      Mark keyMark = mark();
      std::string key = parseString().get<std::string>();
      std::string member = jsonPointerChild(pointer, key);
      if (object.contains(key))
        failAt(keyMark,
               "duplicate key '" + key + "' (first at line " + std::to_string(out_.lines[member]) + ")");
      out_.lines[member] = keyMark.line;
      skipSpace();
      if (peek() != ':') fail("expected ':' after the key '" + key + "', found " + describeHere());
      ++pos_;
      skipSpace();
      if (atEnd()) fail("expected a value for '" + key + "', found the end of the file");
      object[key] = parseValue(member, depth + 1);
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() == '}') {
        ++pos_;
        return object;
      }
      fail("expected ',' or '}' after the value of '" + key + "', found " + describeHere());
    }
  }

  Json parseArray(const std::string& pointer, int depth) {
    ++pos_;  // '['
    Json array = Json::array();
    skipSpace();
    if (peek() == ']') {
      ++pos_;
      return array;
    }
    while (true) {
      skipSpace();
      if (peek() == ']' && !array.empty())
        fail("expected another value after ',', found ']' (a trailing comma)");
      if (atEnd()) fail("expected a value or ']', found the end of the file");
      std::string element = jsonPointerChild(pointer, std::to_string(array.size()));
      out_.lines[element] = line_;
      array.push_back(parseValue(element, depth + 1));
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() == ']') {
        ++pos_;
        return array;
      }
      fail("expected ',' or ']' after an element of the array, found " + describeHere());
    }
  }

  uint32_t parseHex4() {
    if (pos_ + 4 > s_.size()) fail("expected 4 hexadecimal digits after '\\u'");
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      char h = s_[pos_ + k];
      int d = (h >= '0' && h <= '9')   ? h - '0'
              : (h >= 'a' && h <= 'f') ? h - 'a' + 10
              : (h >= 'A' && h <= 'F') ? h - 'A' + 10
                                       : -1;
      if (d < 0) fail("expected 4 hexadecimal digits after '\\u'");
      v = v * 16 + d;
    }
    pos_ += 4;
    return v;
  }

  Json parseString() {
    Mark open = mark();
    ++pos_;  // '"'
    std::string out;
    while (true) {
      if (atEnd()) failAt(open, "unterminated string (no closing '\"')");
      unsigned char c = static_cast<unsigned char>(s_[pos_]);
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (c == '\n') fail("line break inside a string (missing the closing '\"'?)");
      if (c < 0x20) fail(describeHere() + " inside a string; write it as an escape such as \\t");
      if (c == '\\') {
        ++pos_;
        char e = peek();
        ++pos_;
        switch (e) {
          case '"':
            out += '"';
            break;
          case '\\':
            out += '\\';
            break;
          case '/':
            out += '/';
            break;
          case 'b':
            out += '\b';
            break;
          case 'f':
            out += '\f';
            break;
          case 'n':
            out += '\n';
            break;
          case 'r':
            out += '\r';
            break;
          case 't':
            out += '\t';
            break;
          case 'u': {
            uint32_t cp = parseHex4();
            if (cp >= 0xD800 && cp <= 0xDBFF) {
              if (s_.substr(pos_, 2) != "\\u")
                fail("expected a low surrogate '\\uDC00'..'\\uDFFF' after a high surrogate");
              pos_ += 2;
              uint32_t low = parseHex4();
              if (low < 0xDC00 || low > 0xDFFF)
                fail("expected a low surrogate '\\uDC00'..'\\uDFFF' after a high surrogate");
              cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
            } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
              fail("a low surrogate escape without a high surrogate before it");
            }
            appendUtf8(out, cp);
            break;
          }
          default:
            pos_ -= 2;
            fail("invalid escape '\\" + std::string(1, e) +
                 "' in a string (valid: \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX)");
        }
        continue;
      }
      if (c >= 0x80) {
        size_t n = utf8SequenceLength(s_, pos_);
        if (n == 0) fail("invalid UTF-8 in a string");
        out.append(s_.substr(pos_, n));
        pos_ += n;
        continue;
      }
      out += static_cast<char>(c);
      ++pos_;
    }
  }

  Json parseNumber() {
    size_t start = pos_;
    auto digit = [&] { return !atEnd() && s_[pos_] >= '0' && s_[pos_] <= '9'; };
    if (peek() == '-') {
      ++pos_;
      if (!digit()) {
        if (s_.substr(pos_, 8) == "Infinity") fail("NaN and Infinity are not JSON numbers");
        fail("expected a digit after '-', found " + describeHere());
      }
    }
    if (peek() == '0') {
      ++pos_;
      if (digit()) fail("numbers may not have leading zeros");
    } else {
      while (digit()) ++pos_;
    }
    bool integral = true;
    if (peek() == '.') {
      integral = false;
      ++pos_;
      if (!digit()) fail("expected a digit after the decimal point, found " + describeHere());
      while (digit()) ++pos_;
    }
    if (peek() == 'e' || peek() == 'E') {
      integral = false;
      ++pos_;
      if (peek() == '+' || peek() == '-') ++pos_;
      if (!digit()) fail("expected a digit in the exponent, found " + describeHere());
      while (digit()) ++pos_;
    }
    const char* first = s_.data() + start;
    const char* last = s_.data() + pos_;
    if (integral) {
      int64_t i = 0;
      if (auto r = std::from_chars(first, last, i); r.ec == std::errc() && r.ptr == last) return i;
      uint64_t u = 0;
      if (auto r = std::from_chars(first, last, u); r.ec == std::errc() && r.ptr == last) return u;
    }
    double d = 0;
    auto r = std::from_chars(first, last, d);
    if (r.ec != std::errc() || r.ptr != last || !std::isfinite(d)) {
      pos_ = start;
      fail("number out of range: " + std::string(first, last));
    }
    return d;
  }

  std::string_view s_;
  const std::string& name_;
  JsonSource& out_;
  size_t pos_ = 0;
  uint64_t line_ = 1;
  size_t lineStart_ = 0;
};

}  // namespace

uint64_t JsonSource::line(const std::string& pointer) const {
  std::string p = pointer;
  while (true) {
    if (auto it = lines.find(p); it != lines.end()) return it->second;
    if (p.empty()) return 0;
    p.erase(p.rfind('/'));
  }
}

JsonSource parseJsonWithLines(std::string_view text, const std::string& name) {
  JsonSource out;
  Parser(text, name, out).parseDocument();
  return out;
}

std::string jsonPointerChild(const std::string& pointer, std::string_view token) {
  std::string out = pointer + "/";
  for (char c : token) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::vector<std::string> jsonPointerTokens(const std::string& pointer) {
  std::vector<std::string> tokens;
  size_t i = 0;
  while (i < pointer.size()) {
    // pointer[i] == '/'
    size_t end = pointer.find('/', i + 1);
    if (end == std::string::npos) end = pointer.size();
    std::string token;
    for (size_t k = i + 1; k < end; ++k) {
      if (pointer[k] == '~' && k + 1 < end) {
        token += pointer[k + 1] == '1' ? '/' : '~';
        ++k;
      } else {
        token += pointer[k];
      }
    }
    tokens.push_back(std::move(token));
    i = end;
  }
  return tokens;
}

bool isValidUtf8(std::string_view text) {
  for (size_t i = 0; i < text.size();) {
    size_t n = utf8SequenceLength(text, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

size_t editDistance(std::string_view a, std::string_view b) {
  const size_t n = a.size(), m = b.size();
  std::vector<size_t> d((n + 1) * (m + 1));
  auto at = [&](size_t i, size_t j) -> size_t& { return d[i * (m + 1) + j]; };
  for (size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (size_t j = 0; j <= m; ++j) at(0, j) = j;
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      size_t v = std::min({at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        v = std::min(v, at(i - 2, j - 2) + 1);
      at(i, j) = v;
    }
  return at(n, m);
}

std::string closestMatch(std::string_view word, const std::vector<std::string>& candidates) {
  auto lower = [](std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
  };
  const std::string w = lower(word);
  // About one typo per three letters, at least one.
  const size_t limit = std::max<size_t>(1, (w.size() + 1) / 3);
  std::string best;
  size_t bestDistance = std::numeric_limits<size_t>::max();
  for (const std::string& c : candidates) {
    size_t dist = editDistance(w, lower(c));
    if (dist <= limit && dist < bestDistance) {
      best = c;
      bestDistance = dist;
    }
  }
  if (best.empty() && w.size() >= 3)
    for (const std::string& c : candidates)
      if (lower(c).compare(0, w.size(), w) == 0) return c;  // an abbreviation
  return best;
}

}  // namespace photic
