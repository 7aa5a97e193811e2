#pragma once
// Errors of photic. Only cli/main.cpp catches them and picks the exit code:
// InputError (bad file, bad scene, bad flag) exits 2, anything else exits 1.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace photic {

// Something photic itself got wrong (a broken invariant): exit code 1.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Input that photic refuses: the message names the file, the line (or byte offset)
// or element, and what was expected. Exit code 2.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(message) {}

  // "file:line: message" (line 0 means the line is not known).
  static InputError atLine(const std::string& file, uint64_t line, const std::string& message);
  // "file: byte N: message", for binary formats.
  static InputError atByte(const std::string& file, uint64_t offset, const std::string& message);
  // "file: message".
  static InputError inFile(const std::string& file, const std::string& message);
};

}  // namespace photic
