#include "dataset/splits.h"

#include <algorithm>
#include <cmath>

#include "dataset/numpy_random.h"
#include "dataset/vrfolding_export.h"

namespace vrg {
namespace {

Status CheckRatios(const std::array<double, 3>& r) {
  for (double x : r) {
    if (!(x >= 0) || !std::isfinite(x))
      return Status::InvalidArgument("split ratios must be finite and >= 0");
  }
  if (r[0] + r[1] + r[2] <= 0) return Status::InvalidArgument("split ratios must not all be 0");
  return Status::Ok();
}

void SortedUnique(std::vector<std::string>* ids) {
  std::sort(ids->begin(), ids->end());
  ids->erase(std::unique(ids->begin(), ids->end()), ids->end());
}

}  // namespace

StatusOr<Splits> GarmentTrackingSplit(std::vector<std::string> ids,
                                      const std::array<double, 3>& ratios, uint32_t seed) {
  VRG_RETURN_IF_ERROR(CheckRatios(ratios));
  SortedUnique(&ids);
  const int64_t n = static_cast<int64_t>(ids.size());
  const double sum = ratios[0] + ratios[1] + ratios[2];
  std::array<int64_t, 3> k{};
  for (int i = 0; i < 3; ++i) k[i] = static_cast<int64_t>(ratios[i] / sum * static_cast<double>(n));
  k[0] += n - (k[0] + k[1] + k[2]);
  const std::vector<int64_t> perm = NumpyLegacyRandomState(seed).Permutation(n);
  Splits s;
  std::vector<std::string>* out[3] = {&s.train, &s.val, &s.test};
  int64_t at = 0;
  for (int i = 0; i < 3; ++i) {
    for (int64_t j = 0; j < k[i]; ++j) out[i]->push_back(ids[perm[at++]]);
    std::sort(out[i]->begin(), out[i]->end());
  }
  return s;
}

StatusOr<Splits> HashSplit(std::vector<std::string> ids, const std::array<double, 3>& ratios,
                           const std::string& salt) {
  VRG_RETURN_IF_ERROR(CheckRatios(ratios));
  SortedUnique(&ids);
  const double sum = ratios[0] + ratios[1] + ratios[2];
  Splits s;
  for (const std::string& id : ids) {
    uint64_t h = 0xcbf29ce484222325ULL;
    for (unsigned char c : salt + "/" + id) {
      h ^= c;
      h *= 0x100000001b3ULL;
    }
    // Finalise (splitmix64) so nearby ids spread.
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ULL;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebULL;
    h ^= h >> 31;
    const double u = static_cast<double>(h >> 11) * 0x1.0p-53;
    if (u < ratios[0] / sum)
      s.train.push_back(id);
    else if (u < (ratios[0] + ratios[1]) / sum)
      s.val.push_back(id);
    else
      s.test.push_back(id);
  }
  return s;
}

nlohmann::json SplitsJson(const Splits& s) {
  return {{"train", s.train}, {"val", s.val}, {"test", s.test}};
}

StatusOr<nlohmann::json> SplitDataset(const std::string& dataset, const DatasetSplitOptions& o) {
  VRG_ASSIGN_OR_RETURN(const std::vector<std::string> cats, DatasetCategories(dataset));
  if (cats.empty())
    return Status::InvalidArgument(dataset + ": no categories (not a VR-Folding dataset)");
  const bool garmenttracking = o.method == "garmenttracking";
  nlohmann::json j = {{"dataset", dataset},
                      {"method", o.method},
                      {"ratios", o.ratios},
                      {"categories", nlohmann::json::object()}};
  if (garmenttracking)
    j["seed"] = o.seed;
  else
    j["salt"] = o.salt;
  for (const std::string& cat : cats) {
    VRG_ASSIGN_OR_RETURN(const std::vector<std::string> ids, DatasetInstanceIds(dataset, cat));
    VRG_ASSIGN_OR_RETURN(const Splits s, garmenttracking
                                             ? GarmentTrackingSplit(ids, o.ratios, o.seed)
                                             : HashSplit(ids, o.ratios, o.salt));
    j["categories"][cat] = SplitsJson(s);
  }
  return j;
}

}  // namespace vrg
