// A minimal zarr v2 writer (zarr-specs v2.0, zarr-specs.readthedocs.io): a directory store with
// groups
// (.zgroup/.zattrs) and arrays (.zarray) whose chunks are C-order bytes compressed with blosc
// (lz4, byte shuffle) or stored raw, chunk keys joined with "." (zarr's default: one folder of
// chunk files per array) or "/" (nested folders, as older stores have them; still read and
// resumed). Every file is written to a temporary name and renamed, so a killed writer never leaves
// a half chunk. Verified against Debian's zarr-python (tests/interop/check_render_store.py).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"

namespace vrg {

// How a compressed chunk is compressed: blosc with one of its compressors ("blosclz", "lz4",
// "lz4hc", "zlib", "zstd"), a level (1-9) and a shuffle filter (0 none, 1 byte, 2 bit). zarr-python
// (numcodecs' Blosc) reads every combination. The default is lz4 level 1 with byte shuffle:
// `bench/storage_bench` measures the alternatives on the render store (docs/BENCHMARKS.md).
struct BloscCodec {
  std::string cname = "lz4";
  int clevel = 1;
  int shuffle = 1;
  Status Check() const;
  bool operator==(const BloscCodec& o) const {
    return cname == o.cname && clevel == o.clevel && shuffle == o.shuffle;
  }
};

// The largest chunk a reader accepts (bytes): far above any this tool writes (a 16384 x 16384 RGB
// image is 768 MiB), far below what would exhaust memory.
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 30;

enum class ZarrDtype { kU1, kI4, kI8, kF2, kF4 };
const char* ZarrDtypeString(ZarrDtype d);  // "|u1", "<i4", "<i8", "<f2", "<f4"
size_t ZarrDtypeSize(ZarrDtype d);

struct ZarrArraySpec {
  std::vector<int64_t> shape, chunks;
  ZarrDtype dtype = ZarrDtype::kF4;
  nlohmann::json fill_value = 0;  // number, "NaN", or null
  bool compress = true;           // blosc with `codec`; false = raw
  BloscCodec codec;
  // Between a chunk key's indices ("dimension_separator"): '.' (flat: "rgb/3.1.0.0.0") or '/'
  // (nested: "rgb/3/1/0/0/0"). Flat is the default: nested keys cost 4 new folders per image chunk,
  // and those mkdirs take a third of the render store's write time.
  char separator = '.';
};

// IEEE 754 binary16 from binary32, round to nearest even (NaN stays NaN, overflow -> inf).
uint16_t FloatToHalf(float f);
float HalfToFloat(uint16_t h);
// FloatToHalf over an array; uses the CPU's F16C conversion when it has one (same results).
void FloatsToHalves(const float* src, size_t n, uint16_t* dst);

class ZarrStore {
 public:
  // Opens or creates the store directory with its root .zgroup (without it when `zarr_root` is
  // false: a plain output folder for per-view files).
  static StatusOr<ZarrStore> Open(const std::string& path, bool zarr_root = true);
  const std::string& path() const { return path_; }

  // Creates (or keeps) a group; `attrs` (if not null) replaces its .zattrs.
  Status CreateGroup(const std::string& name, const nlohmann::json& attrs) const;
  Status WriteAttributes(const std::string& name, const nlohmann::json& attrs) const;
  // .zattrs of a group or array; null if absent.
  StatusOr<nlohmann::json> ReadAttributes(const std::string& name) const;
  Status CreateArray(const std::string& name, const ZarrArraySpec& spec) const;
  // One full chunk (C order, little-endian, exactly the chunk shape's bytes).
  Status WriteChunk(const std::string& name, const ZarrArraySpec& spec,
                    const std::vector<int64_t>& chunk_index, const void* data, size_t bytes) const;
  bool ChunkExists(const std::string& name, const ZarrArraySpec& spec,
                   const std::vector<int64_t>& chunk_index) const;
  // A whole array as one chunk (chunks = shape; empty dimensions padded to 1). `bytes` may be
  // shorter than the chunk (the rest is zeros), e.g. for empty arrays.
  Status WriteArray(const std::string& name, const std::vector<int64_t>& shape, ZarrDtype dtype,
                    const void* data, size_t bytes, const nlohmann::json& fill_value = 0) const;

  // Reading back (our own stores; the exporters read render stores this way). The array's
  // .zarray must be one this writer makes (C order, no filters, blosc or raw), of rank 1-32,
  // extents >= 0, chunk extents >= 1 and chunks of at most kMaxChunkBytes; errors name the file
  // and field.
  StatusOr<ZarrArraySpec> ReadArraySpec(const std::string& name) const;
  // One chunk's bytes, decompressed; a missing chunk is filled with zeros (callers that need the
  // fill value check ChunkExists). The index must lie inside the array and a blosc header must
  // promise exactly the chunk's size before anything is decompressed.
  StatusOr<std::string> ReadChunk(const std::string& name, const ZarrArraySpec& spec,
                                  const std::vector<int64_t>& chunk_index) const;

 private:
  std::string path_;
};

}  // namespace vrg
