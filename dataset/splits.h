// Train/val/test splits by instance.
//
// GarmentTrackingSplit reproduces SparseUnet3DTrackingDataModule2.prepare_data exactly: the
// sorted unique instance ids; counts = int64(ratios / sum(ratios) * n) (truncation), the remainder
// to train; numpy's legacy RandomState(seed).permutation(n); train, val, test = consecutive runs of
// the permutation. HashSplit is for growing datasets: each instance goes to a split by a hash of
// its id and a salt, so adding instances never moves existing ones.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"

namespace vrg {

struct Splits {
  std::vector<std::string> train, val, test;  // instance ids, each sorted
};

StatusOr<Splits> GarmentTrackingSplit(std::vector<std::string> instance_ids,
                                      const std::array<double, 3>& ratios, uint32_t seed);
StatusOr<Splits> HashSplit(std::vector<std::string> instance_ids,
                           const std::array<double, 3>& ratios, const std::string& salt);

// {"method", "ratios", "seed"/"salt", "train": [...], "val": [...], "test": [...]}.
nlohmann::json SplitsJson(const Splits& s);

struct DatasetSplitOptions {
  // "garmenttracking" (GarmentTrackingSplit with `seed`) or "hash" (HashSplit with `salt`).
  std::string method = "garmenttracking";
  std::array<double, 3> ratios = {8, 1, 1};  // train : val : test
  uint32_t seed = 0;
  std::string salt;
};

// A whole VR-Folding dataset's splits.json: every category's instances split, with the method
// and its seed or salt.
StatusOr<nlohmann::json> SplitDataset(const std::string& dataset, const DatasetSplitOptions& o);

}  // namespace vrg
