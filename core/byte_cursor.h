// The byte cursor of the binary formats' sequential parsers and encoders (recordings, the pose
// bridge), and the little-endian loads of the fixed-offset readers (raw device logs, usbmon
// captures): memcpy'd, so unaligned offsets are fine; the build targets little-endian hosts only.
//
// ByteCursor reads a span whose first byte sits at `base_offset` of the file or packet, so its
// errors name the file's or packet's byte: the first read past the end fails with "byte N: <unit>
// ends inside field '<field>'", and a parser's own checks fail with FailAt ("byte N: ...") or
// FailField ("byte N (field): ..."). The first error wins; reads after it return zeros.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace vrg {

class ByteCursor {
 public:
  ByteCursor(const void* data, size_t size, uint64_t base_offset = 0, const char* unit = "data")
      : d_(static_cast<const char*>(data)), n_(size), base_(base_offset), unit_(unit) {}
  ByteCursor(std::string_view data, uint64_t base_offset, const char* unit = "data")
      : ByteCursor(data.data(), data.size(), base_offset, unit) {}

  template <typename T>
  T Get(const char* field) {
    T v{};
    const char* p = nullptr;
    if (Take(sizeof(T), field, &p)) std::memcpy(&v, p, sizeof(T));
    return v;
  }
  uint8_t U8(const char* field) { return Get<uint8_t>(field); }
  uint16_t U16(const char* field) { return Get<uint16_t>(field); }
  uint32_t U32(const char* field) { return Get<uint32_t>(field); }
  int32_t I32(const char* field) { return Get<int32_t>(field); }
  uint64_t U64(const char* field) { return Get<uint64_t>(field); }
  int64_t I64(const char* field) { return Get<int64_t>(field); }
  float F32(const char* field) { return Get<float>(field); }
  // The next `n` bytes as a view into the span.
  bool Bytes(size_t n, const char* field, std::string_view* out) {
    const char* p = nullptr;
    if (!Take(n, field, &p)) return false;
    *out = std::string_view(p, n);
    return true;
  }

  uint64_t offset() const { return base_ + pos_; }  // of the next byte
  size_t remaining() const { return n_ - pos_; }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  void Fail(const std::string& message) { FailAt(offset(), message); }
  void FailAt(uint64_t offset, const std::string& message) {
    if (error_.empty()) error_ = "byte " + std::to_string(offset) + ": " + message;
  }
  void FailField(uint64_t offset, const std::string& field, const std::string& what) {
    if (error_.empty()) error_ = "byte " + std::to_string(offset) + " (" + field + "): " + what;
  }

 private:
  bool Take(size_t n, const char* field, const char** p) {
    if (!ok()) return false;
    if (n_ - pos_ < n) {
      Fail(std::string(unit_) + " ends inside field '" + field + "'");
      return false;
    }
    *p = d_ + pos_;
    pos_ += n;
    return true;
  }
  const char* d_;
  size_t n_;
  uint64_t base_;
  const char* unit_;
  size_t pos_ = 0;
  std::string error_;
};

// Appends little-endian fields to a byte string or vector.
template <typename Bytes>
class BasicByteWriter {
 public:
  explicit BasicByteWriter(Bytes* out) : out_(out) {}
  template <typename T>
  void Put(T v) {
    Raw(&v, sizeof(T));
  }
  void U8(uint8_t v) { Put(v); }
  void U16(uint16_t v) { Put(v); }
  void U32(uint32_t v) { Put(v); }
  void I32(int32_t v) { Put(v); }
  void U64(uint64_t v) { Put(v); }
  void I64(int64_t v) { Put(v); }
  void F32(float v) { Put(v); }
  void Raw(const void* p, size_t n) {
    const auto* b = static_cast<const typename Bytes::value_type*>(p);
    out_->insert(out_->end(), b, b + n);
  }

 private:
  Bytes* out_;
};
using ByteWriter = BasicByteWriter<std::string>;
using PacketWriter = BasicByteWriter<std::vector<uint8_t>>;

// One little-endian scalar at `p`, or appended to `out`.
template <typename T>
T LoadLittle(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
template <typename T>
void AppendLittle(std::string* out, T v) {
  BasicByteWriter<std::string>(out).Put(v);
}

}  // namespace vrg
