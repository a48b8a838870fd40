// libFuzzer target: the readers of stores and datasets: `export vrfolding` over a render store
// (group attributes, every array against the layout), `dataset check` (InspectDataset), the
// validation stage's sample reader (LoadSample) and the scoring of a --model-cmd prediction
// zarr (ScorePredictions). The input is a packed file tree (fuzz_tree.h); its first byte picks
// the reader, and the tree is laid out as that reader expects: store/GROUP/... for export,
// ds/<Category>/samples/KEY/... for the others (prediction: pred/samples/KEY/...).
#include <cstdint>
#include <string>

#include "dataset/dataset_check.h"
#include "dataset/vrfolding_export.h"
#include "fuzz/fuzz_tree.h"
#include "validation/predictions.h"
#include "validation/samples.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  vrg::fuzz::FileTree files(data + 1, size - 1);
  const std::string root = files.root();
  switch (data[0] % 4) {
    case 0: {
      vrg::ExportOptions o;
      o.points = 64;
      o.min_garment_points = 1;
      o.min_voxels = 1;
      o.volume_size = 8;
      (void)vrg::ExportVrFolding({root + "/store"}, root + "/out", o, nullptr);
      break;
    }
    case 1:
      (void)vrg::InspectDataset(root + "/ds", true);
      break;
    case 2: {
      auto ds = vrg::ZarrStore::Open(root + "/ds", false);
      if (ds.ok()) (void)vrg::LoadSample(*ds, "Top/samples/00000_Top_000000_000000");
      break;
    }
    case 3:
      (void)vrg::ScorePredictions(root + "/pred", root + "/ds", "Top");
      break;
  }
  return 0;
}
