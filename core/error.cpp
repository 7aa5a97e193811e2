#include "core/error.h"

namespace photic {

InputError InputError::atLine(const std::string& file, uint64_t line, const std::string& message) {
  if (line == 0) return inFile(file, message);
  return InputError(file + ":" + std::to_string(line) + ": " + message);
}

InputError InputError::atByte(const std::string& file, uint64_t offset, const std::string& message) {
  return InputError(file + ": byte " + std::to_string(offset) + ": " + message);
}

InputError InputError::inFile(const std::string& file, const std::string& message) {
  return InputError(file + ": " + message);
}

}  // namespace photic
