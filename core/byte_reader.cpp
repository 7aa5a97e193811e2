#include "core/byte_reader.h"

#include "core/error.h"

namespace photic {

void ByteReader::seek(size_t offset) {
  if (offset > data_.size())
    failAt(offset, "offset beyond the end of the file (" + std::to_string(data_.size()) + " bytes)");
  pos_ = offset;
}

void ByteReader::skip(size_t bytes, const char* what) {
  require(bytes, what);
  pos_ += bytes;
}

void ByteReader::require(uint64_t bytes, const char* what) const {
  if (bytes > remaining())
    fail(std::string("expected ") + what + " (" + std::to_string(bytes) + " bytes), but the file ends after " +
         std::to_string(remaining()) + " more bytes");
}

void ByteReader::checkFits(uint64_t n, uint64_t bytesEach, const char* what) const {
  if (bytesEach != 0 && n > remaining() / bytesEach)
    fail(std::string("expected ") + std::to_string(n) + " " + what + " of " + std::to_string(bytesEach) +
         " bytes, but only " + std::to_string(remaining()) + " bytes are left (truncated file or wrong count)");
}

void ByteReader::fail(const std::string& message) const { throw InputError::atByte(file_, pos_, message); }

void ByteReader::failAt(uint64_t offset, const std::string& message) const {
  throw InputError::atByte(file_, offset, message);
}

}  // namespace photic
