#include "mesh/io/base64.h"

#include <array>
#include <cstdint>

namespace photic {

namespace {
constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

constexpr std::array<signed char, 256> makeDecodeTable() {
  std::array<signed char, 256> t{};
  for (auto& v : t) v = -1;
  for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = static_cast<signed char>(i);
  return t;
}
constexpr auto kDecode = makeDecodeTable();

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
}  // namespace

void base64Append(std::string_view bytes, std::string& out) {
  out.reserve(out.size() + (bytes.size() + 2) / 3 * 4);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  size_t i = 0, n = bytes.size();
  for (; i + 3 <= n; i += 3) {
    uint32_t v = (uint32_t{p[i]} << 16) | (uint32_t{p[i + 1]} << 8) | p[i + 2];
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (n - i == 1) {
    uint32_t v = uint32_t{p[i]} << 16;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (n - i == 2) {
    uint32_t v = (uint32_t{p[i]} << 16) | (uint32_t{p[i + 1]} << 8);
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
}

size_t base64Decode(std::string_view text, std::string& out) {
  const size_t base = out.size();
  out.resize(base + text.size() / 4 * 3 + 3);  // at most 3 bytes per 4 characters
  char* o = out.data() + base;
  uint32_t acc = 0;
  int have = 0;           // sextets in the current group
  int pad = 0;            // '=' seen in the current group
  size_t groupStart = 0;  // offset of the group's first character, for errors
  const size_t n = text.size();
  const auto* t = reinterpret_cast<const unsigned char*>(text.data());
  for (size_t i = 0; i < n; ++i) {
    // Whole groups of four plain characters, the common case.
    if (have == 0 && pad == 0) {
      while (i + 4 <= n) {
        const int a = kDecode[t[i]], b = kDecode[t[i + 1]], c = kDecode[t[i + 2]], d = kDecode[t[i + 3]];
        if ((a | b | c | d) < 0) break;
        const uint32_t v = (uint32_t(a) << 18) | (uint32_t(b) << 12) | (uint32_t(c) << 6) | uint32_t(d);
        *o++ = static_cast<char>(v >> 16);
        *o++ = static_cast<char>((v >> 8) & 0xff);
        *o++ = static_cast<char>(v & 0xff);
        i += 4;
      }
      if (i >= n) break;
    }
    const char c = static_cast<char>(t[i]);
    if (isSpace(c)) continue;
    if (have + pad == 0) groupStart = i;
    if (c == '=') {
      if (have < 2) return i;  // "x===" or "====" is no group
      ++pad;
    } else {
      const int v = kDecode[t[i]];
      if (v < 0 || pad > 0) return i;
      acc = (acc << 6) | static_cast<uint32_t>(v);
      ++have;
    }
    if (have + pad == 4) {
      acc <<= 6 * pad;
      *o++ = static_cast<char>(acc >> 16);
      if (have >= 3) *o++ = static_cast<char>((acc >> 8) & 0xff);
      if (have == 4) *o++ = static_cast<char>(acc & 0xff);
      acc = 0;
      have = pad = 0;
    }
  }
  if (pad > 0 || have == 1) return groupStart;
  if (have > 0) {  // unpadded end
    acc <<= 6 * (4 - have);
    *o++ = static_cast<char>(acc >> 16);
    if (have == 3) *o++ = static_cast<char>((acc >> 8) & 0xff);
  }
  out.resize(static_cast<size_t>(o - out.data()));
  return std::string_view::npos;
}

}  // namespace photic
