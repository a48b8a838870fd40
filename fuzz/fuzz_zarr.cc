// libFuzzer target: the zarr reader (zarr/zarr_store.h): .zarray and .zattrs parsing, the size
// checks, chunk index checks and blosc decompression. The input is a packed file tree
// (fuzz_tree.h) holding an array "a" (a/.zarray, a/.zattrs, chunk files) and a group's .zattrs.
#include <cstdint>
#include <string>

#include "fuzz/fuzz_tree.h"
#include "zarr/zarr_store.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  vrg::fuzz::FileTree files(data, size);
  auto store = vrg::ZarrStore::Open(files.root(), false);
  if (!store.ok()) return 0;
  (void)store->ReadAttributes("");
  (void)store->ReadAttributes("a");
  auto spec = store->ReadArraySpec("a");
  if (!spec.ok()) return 0;
  std::vector<int64_t> index(spec->shape.size(), 0);
  for (int k = 0; k < 4; ++k) {
    (void)store->ReadChunk("a", *spec, index);
    if (!index.empty()) ++index[0];
  }
  return 0;
}
