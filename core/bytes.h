// Little-endian scalars in byte buffers (the on-disk and on-wire formats are little-endian; the
// build targets little-endian hosts only): memcpy, so unaligned offsets are fine.
#pragma once

#include <cstring>
#include <string>

namespace vrg {

template <typename T>
T LoadLittle(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <typename T>
void AppendLittle(std::string* out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out->append(b, sizeof(T));
}

}  // namespace vrg
