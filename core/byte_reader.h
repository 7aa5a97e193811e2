#pragma once
// Bounds-checked reads of binary data with a chosen byte order. Every error names the
// file and the byte offset.
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

namespace photic {

class ByteReader {
 public:
  ByteReader(std::string_view data, std::string file, bool bigEndian = false)
      : data_(data), file_(std::move(file)), big_(bigEndian) {}

  void setBigEndian(bool big) { big_ = big; }
  bool bigEndian() const { return big_; }
  size_t offset() const { return pos_; }
  size_t size() const { return data_.size(); }
  size_t remaining() const { return data_.size() - pos_; }
  void seek(size_t offset);
  void skip(size_t bytes, const char* what);
  std::string_view data() const { return data_; }
  const std::string& file() const { return file_; }

  // Fails unless `bytes` more bytes are there.
  void require(uint64_t bytes, const char* what) const;
  // Fails unless n items of bytesEach bytes fit in what is left.
  void checkFits(uint64_t n, uint64_t bytesEach, const char* what) const;

  template <class T>
  T read(const char* what) {
    static_assert(std::is_arithmetic_v<T>);
    require(sizeof(T), what);
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return swapIfNeeded(v);
  }

  // Reads n values of type T (the file's type) into out[0..n), converting to U.
  template <class T, class U>
  void readArray(U* out, uint64_t n, const char* what) {
    checkFits(n, sizeof(T), what);
    const char* p = data_.data() + pos_;
    for (uint64_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, p + i * sizeof(T), sizeof(T));
      out[i] = static_cast<U>(swapIfNeeded(v));
    }
    pos_ += n * sizeof(T);
  }

  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void failAt(uint64_t offset, const std::string& message) const;

 private:
  template <class T>
  T swapIfNeeded(T v) const {
    if (big_ == (std::endian::native == std::endian::big) || sizeof(T) == 1) return v;
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    std::memcpy(&v, b, sizeof(T));
    return v;
  }

  std::string_view data_;
  std::string file_;
  bool big_;
  size_t pos_ = 0;
};

}  // namespace photic
