#include "zarr/zarr_store.h"

#include <blosc.h>
#include <immintrin.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/cpu_features.h"
#include "core/file_util.h"

namespace vrg {

const char* ZarrDtypeString(ZarrDtype d) {
  switch (d) {
    case ZarrDtype::kU1:
      return "|u1";
    case ZarrDtype::kI4:
      return "<i4";
    case ZarrDtype::kI8:
      return "<i8";
    case ZarrDtype::kF2:
      return "<f2";
    case ZarrDtype::kF4:
      return "<f4";
  }
  return "|u1";
}

size_t ZarrDtypeSize(ZarrDtype d) {
  switch (d) {
    case ZarrDtype::kU1:
      return 1;
    case ZarrDtype::kF2:
      return 2;
    case ZarrDtype::kI4:
    case ZarrDtype::kF4:
      return 4;
    case ZarrDtype::kI8:
      return 8;
  }
  return 1;
}

uint16_t FloatToHalf(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  const uint16_t sign = static_cast<uint16_t>((x >> 16) & 0x8000u);
  const uint32_t exp = (x >> 23) & 0xffu;
  uint32_t mant = x & 0x7fffffu;
  if (exp == 0xff) return static_cast<uint16_t>(sign | 0x7c00u | (mant ? 0x200u : 0));  // inf/NaN
  const int e = static_cast<int>(exp) - 127 + 15;
  if (e >= 31) return static_cast<uint16_t>(sign | 0x7c00u);  // overflow -> inf
  if (e <= 0) {
    // Subnormal half (or zero): shift the mantissa (with its implicit 1) into place, rounding.
    if (e < -10) return sign;
    mant |= 0x800000u;
    const int shift = 14 - e;  // 24-bit significand -> 10-bit at exponent e
    uint32_t h = mant >> shift;
    const uint32_t rem = mant & ((1u << shift) - 1), half = 1u << (shift - 1);
    if (rem > half || (rem == half && (h & 1u))) ++h;
    return static_cast<uint16_t>(sign | h);
  }
  uint32_t h = (static_cast<uint32_t>(e) << 10) | (mant >> 13);
  const uint32_t rem = mant & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) ++h;  // may carry into the exponent: fine
  return static_cast<uint16_t>(sign | h);
}

float HalfToFloat(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exp = (h >> 10) & 0x1fu, mant = h & 0x3ffu;
  float f;
  if (exp == 0) {
    f = std::ldexp(static_cast<float>(mant), -24);
    return sign ? -f : f;
  }
  uint32_t x;
  if (exp == 31)
    x = sign | 0x7f800000u | (mant << 13);
  else
    x = sign | ((exp - 15 + 127) << 23) | (mant << 13);
  std::memcpy(&f, &x, 4);
  return f;
}

#if defined(__x86_64__)
namespace {
__attribute__((target("avx,f16c"))) void FloatsToHalvesF16c(const float* src, size_t n,
                                                            uint16_t* dst) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 v = _mm256_loadu_ps(src + i);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i),
                     _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
  }
  for (; i < n; ++i) dst[i] = FloatToHalf(src[i]);
}
}  // namespace
#endif

void FloatsToHalves(const float* src, size_t n, uint16_t* dst) {
#if defined(__x86_64__)
  static const bool f16c = CpuHasF16c();
  if (f16c) {
    FloatsToHalvesF16c(src, n, dst);
    return;
  }
#endif
  for (size_t i = 0; i < n; ++i) dst[i] = FloatToHalf(src[i]);
}

namespace {

std::string Join(const std::string& a, const std::string& b) { return b.empty() ? a : a + "/" + b; }

// The file of a chunk: the array's folder, then the chunk's indices joined by the separator.
std::string ChunkPath(const std::string& store, const std::string& array, char separator,
                      const std::vector<int64_t>& index) {
  std::string p = Join(store, array);
  for (size_t d = 0; d < index.size(); ++d) {
    p += d == 0 ? '/' : separator;
    p += std::to_string(index[d]);
  }
  return p;
}

// Attributes (.zattrs: a render's settings and its "complete" flag) are fsynced; the structure
// files (.zgroup, .zarray) are not, as chunks are not: they are rewritten the same on every
// creation, and a killed writer loses nothing either way (the page cache outlives the process).
// Writing 22 small files took ~7.4 ms with an fsync each and ~2.3 ms without (this VM's disk).
Status WriteJson(const std::string& path, const nlohmann::json& j, bool sync) {
  return WriteFileAtomic(path, j.dump(2), sync);
}

}  // namespace

StatusOr<ZarrStore> ZarrStore::Open(const std::string& path, bool zarr_root) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) return Status::IoError(path + ": cannot create the store: " + ec.message());
  ZarrStore s;
  s.path_ = path;
  struct stat st;
  if (zarr_root && ::stat((path + "/.zgroup").c_str(), &st) != 0) {
    VRG_RETURN_IF_ERROR(WriteJson(path + "/.zgroup", {{"zarr_format", 2}}, false));
  }
  return s;
}

Status ZarrStore::CreateGroup(const std::string& name, const nlohmann::json& attrs) const {
  const std::string dir = Join(path_, name);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create: " + ec.message());
  VRG_RETURN_IF_ERROR(WriteJson(dir + "/.zgroup", {{"zarr_format", 2}}, false));
  if (!attrs.is_null()) VRG_RETURN_IF_ERROR(WriteJson(dir + "/.zattrs", attrs, true));
  return Status::Ok();
}

Status ZarrStore::WriteAttributes(const std::string& name, const nlohmann::json& attrs) const {
  return WriteJson(Join(path_, name) + "/.zattrs", attrs, true);
}

StatusOr<nlohmann::json> ZarrStore::ReadAttributes(const std::string& name) const {
  const std::string p = Join(path_, name) + "/.zattrs";
  struct stat st;
  if (::stat(p.c_str(), &st) != 0) return nlohmann::json(nullptr);
  VRG_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(p));
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return Status::DataLoss(p + ": not valid JSON");
  return j;
}

Status BloscCodec::Check() const {
  static const char* const kNames[] = {"blosclz", "lz4", "lz4hc", "zlib", "zstd"};
  if (std::find(std::begin(kNames), std::end(kNames), cname) == std::end(kNames))
    return Status::InvalidArgument("blosc compressor '" + cname +
                                   "' (blosclz, lz4, lz4hc, zlib, zstd)");
  if (clevel < 1 || clevel > 9)
    return Status::InvalidArgument("blosc level " + std::to_string(clevel) + " (1-9)");
  if (shuffle < 0 || shuffle > 2)
    return Status::InvalidArgument("blosc shuffle " + std::to_string(shuffle) + " (0, 1, 2)");
  return Status::Ok();
}

Status ZarrStore::CreateArray(const std::string& name, const ZarrArraySpec& spec) const {
  if (spec.shape.size() != spec.chunks.size() || spec.shape.empty())
    return Status::InvalidArgument(name + ": shape and chunks must have the same, non-zero rank");
  const std::string dir = Join(path_, name);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Status::IoError(dir + ": cannot create: " + ec.message());
  nlohmann::json compressor = nullptr;
  if (spec.compress) {
    compressor = {{"id", "blosc"},
                  {"cname", spec.codec.cname},
                  {"clevel", spec.codec.clevel},
                  {"shuffle", spec.codec.shuffle},
                  {"blocksize", 0}};
  }
  const nlohmann::json zarray = {{"zarr_format", 2},
                                 {"shape", spec.shape},
                                 {"chunks", spec.chunks},
                                 {"dtype", ZarrDtypeString(spec.dtype)},
                                 {"compressor", compressor},
                                 {"fill_value", spec.fill_value},
                                 {"order", "C"},
                                 {"filters", nullptr},
                                 {"dimension_separator", std::string(1, spec.separator)}};
  return WriteJson(dir + "/.zarray", zarray, false);
}

bool ZarrStore::ChunkExists(const std::string& name, const ZarrArraySpec& spec,
                            const std::vector<int64_t>& index) const {
  struct stat st;
  return ::stat(ChunkPath(path_, name, spec.separator, index).c_str(), &st) == 0;
}

Status ZarrStore::WriteChunk(const std::string& name, const ZarrArraySpec& spec,
                             const std::vector<int64_t>& index, const void* data,
                             size_t bytes) const {
  size_t expected = ZarrDtypeSize(spec.dtype);
  for (int64_t c : spec.chunks) expected *= static_cast<size_t>(c);
  if (bytes != expected || index.size() != spec.chunks.size()) {
    return Status::InvalidArgument(name + ": chunk of " + std::to_string(bytes) +
                                   " bytes, expected " + std::to_string(expected));
  }
  const std::string key = ChunkPath(path_, name, spec.separator, index);
  if (spec.separator == '/') {
    // Parent folders of nested keys ("0/1/2" -> folders 0/1); flat keys live in the array's.
    std::error_code ec;
    const std::string parent = key.substr(0, key.rfind('/'));
    std::filesystem::create_directories(parent, ec);
    if (ec) return Status::IoError(parent + ": cannot create: " + ec.message());
  }
  if (!spec.compress) {
    return WriteFileAtomic(key, std::string_view(static_cast<const char*>(data), bytes), false);
  }
  // Per-thread scratch that keeps its capacity: no fresh pages per chunk.
  thread_local std::string out;
  if (out.size() < bytes + BLOSC_MAX_OVERHEAD) out.resize(bytes + BLOSC_MAX_OVERHEAD);
  const int n =
      blosc_compress_ctx(spec.codec.clevel, spec.codec.shuffle, ZarrDtypeSize(spec.dtype), bytes,
                         data, out.data(), out.size(), spec.codec.cname.c_str(), 0, 1);
  if (n <= 0)
    return Status::Internal(key + ": blosc compression failed (" + std::to_string(n) + ")");
  return WriteFileAtomic(key, std::string_view(out.data(), static_cast<size_t>(n)), /*sync=*/false);
}

Status ZarrStore::WriteArray(const std::string& name, const std::vector<int64_t>& shape,
                             ZarrDtype dtype, const void* data, size_t bytes,
                             const nlohmann::json& fill_value) const {
  ZarrArraySpec spec;
  spec.shape = shape;
  spec.chunks = shape;
  for (int64_t& c : spec.chunks) c = std::max<int64_t>(c, 1);
  spec.dtype = dtype;
  spec.fill_value = fill_value;
  VRG_RETURN_IF_ERROR(CreateArray(name, spec));
  size_t expected = ZarrDtypeSize(dtype);
  for (int64_t c : spec.chunks) expected *= static_cast<size_t>(c);
  std::string chunk(static_cast<const char*>(data), std::min(bytes, expected));
  chunk.resize(expected, '\0');
  return WriteChunk(name, spec, std::vector<int64_t>(shape.size(), 0), chunk.data(), chunk.size());
}

namespace {

// Sizes a reader can trust before it allocates anything: rank 1-32, every extent >= 0, every chunk
// extent >= 1, and a chunk of at most kMaxChunkBytes.
StatusOr<ZarrArraySpec> CheckSpecSizes(const std::string& p, const ZarrArraySpec& s) {
  if (s.shape.empty() || s.shape.size() > 32)
    return Status::AtField(StatusCode::kDataLoss, p, "shape", "rank must be 1 to 32");
  uint64_t chunk_bytes = ZarrDtypeSize(s.dtype);
  for (size_t k = 0; k < s.shape.size(); ++k) {
    const std::string at = "[" + std::to_string(k) + "]";
    if (s.shape[k] < 0 || s.shape[k] > (int64_t{1} << 48))
      return Status::AtField(StatusCode::kDataLoss, p, "shape" + at,
                             std::to_string(s.shape[k]) + " is not an extent in [0, 2^48]");
    if (s.chunks[k] < 1)
      return Status::AtField(StatusCode::kDataLoss, p, "chunks" + at,
                             std::to_string(s.chunks[k]) + " is not a positive chunk extent");
    if (static_cast<uint64_t>(s.chunks[k]) > kMaxChunkBytes / chunk_bytes)
      chunk_bytes = kMaxChunkBytes + 1;
    else
      chunk_bytes *= static_cast<uint64_t>(s.chunks[k]);
    if (chunk_bytes > kMaxChunkBytes)
      return Status::AtField(StatusCode::kDataLoss, p, "chunks",
                             "a chunk of more than " + std::to_string(kMaxChunkBytes >> 20) +
                                 " MiB: larger than any this tool writes or reads");
  }
  return s;
}

}  // namespace

StatusOr<ZarrArraySpec> ZarrStore::ReadArraySpec(const std::string& name) const {
  const std::string p = Join(path_, name) + "/.zarray";
  VRG_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(p));
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Status::DataLoss(p + ": not valid JSON");
  ZarrArraySpec s;
  try {
    s.shape = j.at("shape").get<std::vector<int64_t>>();
    s.chunks = j.at("chunks").get<std::vector<int64_t>>();
    const std::string dt = j.at("dtype").get<std::string>();
    bool found = false;
    for (ZarrDtype d :
         {ZarrDtype::kU1, ZarrDtype::kI4, ZarrDtype::kI8, ZarrDtype::kF2, ZarrDtype::kF4}) {
      if (dt == ZarrDtypeString(d)) {
        s.dtype = d;
        found = true;
      }
    }
    if (!found) return Status::DataLoss(p + ": field 'dtype': unsupported \"" + dt + "\"");
    s.fill_value = j.at("fill_value");
    const nlohmann::json& compressor = j.at("compressor");
    if (!compressor.is_null() &&
        !(compressor.is_object() && compressor.value("id", nlohmann::json()) == "blosc"))
      return Status::AtField(
          StatusCode::kDataLoss, p, "compressor",
          "unsupported " + compressor.dump().substr(0, 80) + " (only blosc or none)");
    s.compress = !compressor.is_null();
    if (s.compress) {
      s.codec.cname = compressor.value("cname", "lz4");
      s.codec.clevel = compressor.value("clevel", 5);
      // Reading needs none of these (a blosc header says how its chunk was packed), so stores
      // from other writers (clevel 0, autoshuffle, snappy) read; a resumed writer checks them.
      s.codec.shuffle = compressor.value("shuffle", 1);
    }
    const std::string sep = j.value("dimension_separator", ".");  // zarr v2: "." when absent
    if (sep != "." && sep != "/")
      return Status::DataLoss(p + ": field 'dimension_separator': unsupported \"" + sep + "\"");
    s.separator = sep[0];
    if (j.value("order", "C") != "C" || !j.at("filters").is_null())
      return Status::DataLoss(p + ": only C order without filters is supported");
  } catch (const std::exception& e) {
    return Status::DataLoss(p + ": " + e.what());
  }
  if (s.shape.size() != s.chunks.size())
    return Status::DataLoss(p + ": shape and chunks differ in rank");
  return CheckSpecSizes(p, s);
}

StatusOr<std::string> ZarrStore::ReadChunk(const std::string& name, const ZarrArraySpec& spec,
                                           const std::vector<int64_t>& index) const {
  VRG_RETURN_IF_ERROR(CheckSpecSizes(Join(path_, name), spec).status());
  if (index.size() != spec.shape.size())
    return Status::InvalidArgument(Join(path_, name) + ": chunk index of the wrong rank");
  size_t bytes = ZarrDtypeSize(spec.dtype);
  for (size_t k = 0; k < spec.chunks.size(); ++k) {
    bytes *= static_cast<size_t>(spec.chunks[k]);
    const int64_t grid =
        (std::max<int64_t>(spec.shape[k], 1) + spec.chunks[k] - 1) / spec.chunks[k];
    if (index[k] < 0 || index[k] >= grid)
      return Status::InvalidArgument(Join(path_, name) + ": chunk index " +
                                     std::to_string(index[k]) + " outside the array (axis " +
                                     std::to_string(k) + ")");
  }
  const std::string key = ChunkPath(path_, name, spec.separator, index);
  struct stat st;
  if (::stat(key.c_str(), &st) != 0) return std::string(bytes, '\0');
  VRG_ASSIGN_OR_RETURN(std::string data, ReadFileToString(key));
  if (!spec.compress) {
    if (data.size() != bytes)
      return Status::DataLoss(key + ": chunk has " + std::to_string(data.size()) +
                              " bytes, expected " + std::to_string(bytes));
    return data;
  }
  size_t nbytes = 0, cbytes = 0, block = 0;
  if (data.size() < 16) return Status::DataLoss(key + ": not a blosc chunk (too short)");
  blosc_cbuffer_sizes(data.data(), &nbytes, &cbytes, &block);
  if (nbytes != bytes || cbytes != data.size())
    return Status::DataLoss(key + ": blosc header says " + std::to_string(nbytes) + " bytes (" +
                            std::to_string(cbytes) + " compressed), expected " +
                            std::to_string(bytes) + " (" + std::to_string(data.size()) + ")");
  std::string out(bytes, '\0');
  const int n = blosc_decompress_ctx(data.data(), out.data(), out.size(), 1);
  if (n < 0 || static_cast<size_t>(n) != bytes)
    return Status::DataLoss(key + ": blosc decompression failed");
  return out;
}

}  // namespace vrg
