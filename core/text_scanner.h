#pragma once
// Token scanner for ASCII mesh formats. Tracks line numbers so that every error names
// file:line and what was expected. Numbers are parsed with std::from_chars (no locale);
// a NaN or Inf is refused where a number is read.
#include <cstdint>
#include <string>
#include <string_view>

namespace photic {

class TextScanner {
 public:
  // data must outlive the scanner. commentChar starts a comment up to the end of line
  // ('\0' for none).
  TextScanner(std::string_view data, std::string file, char commentChar = '\0');

  // True when only whitespace and comments remain.
  bool atEnd();
  // The next whitespace-separated token; fails with "expected <what>" at end of input.
  std::string_view token(const char* what);
  // The next token, or an empty view at end of input.
  std::string_view tryToken();
  // The next token as a finite double / signed integer / count.
  double number(const char* what);
  int64_t integer(const char* what);
  // A non-negative integer that is at most maxValue.
  uint64_t count(const char* what, uint64_t maxValue);
  // Requires the next token to equal word (case-insensitive).
  void expectWord(std::string_view word);
  // The rest of the current line (without the newline), and moves past it.
  std::string_view restOfLine();
  // Moves to the start of the next line.
  void skipLine();
  // Skips whitespace (and comments), stopping at the next token.
  void skipSpace();
  // True when another token follows on the current line (blanks, '\r' and a comment do not
  // count). Looks ahead without moving the scanner.
  bool moreOnLine() const;

  // Line of the last token returned (1-based); offset of the read position.
  uint64_t line() const { return tokenLine_; }
  uint64_t currentLine() const { return line_; }
  size_t offset() const { return pos_; }
  void seek(size_t offset);
  size_t remaining() const { return data_.size() - pos_; }
  std::string_view data() const { return data_; }
  const std::string& file() const { return file_; }

  // Fails unless n items of at least minBytesEach bytes each could still fit in the
  // input: protects against a header count that would allocate terabytes.
  void checkFits(uint64_t n, uint64_t minBytesEach, const char* what) const;

  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void failAt(uint64_t line, const std::string& message) const;

 private:
  std::string_view data_;
  std::string file_;
  char comment_;
  size_t pos_ = 0;
  uint64_t line_ = 1;
  uint64_t tokenLine_ = 1;
};

// Appends the UTF-8 encoding of code point cp (at most 0x10FFFF) to out.
void appendUtf8(std::string& out, uint32_t cp);

// ASCII case-insensitive equality.
bool equalsNoCase(std::string_view a, std::string_view b);

// Shows a token in an error message, shortened and with control bytes escaped.
std::string quoteToken(std::string_view token);

}  // namespace photic
