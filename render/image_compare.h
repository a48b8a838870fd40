// How closely two renders of the same view agree (a backend against another, a rig change): the
// figures of the cross-check in docs/RENDERING.md.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "core/status.h"
#include "render/embree_renderer.h"

namespace vrg {

struct ViewAgreement {
  int64_t pixels = 0;
  int64_t same_mask = 0;     // pixels with the same label
  int64_t compared = 0;      // garment pixels whose 8 neighbours are garment in both
  int64_t depth_within = 0;  // of those, depth within 1 mm
  double nocs_sum = 0;       // of those, the sum of the mean per-channel |NOCS difference|
  double rgb_sq = 0;         // the sum of squared RGB differences over all pixels and channels

  void Add(const ViewAgreement& o);
  double mask() const { return pixels ? double(same_mask) / pixels : 0; }
  double depth_1mm() const { return compared ? double(depth_within) / compared : 0; }
  double nocs_mean() const { return compared ? nocs_sum / compared : 0; }
  double psnr_db() const;  // 99 when identical
  nlohmann::json ToJson() const;
};

// The two views must have the same size.
ViewAgreement CompareViews(const ViewImages& a, const ViewImages& b);

// Every group two render stores share, frame by frame and view by view (same frames and image
// sizes required): per group and overall.
struct StoreComparison {
  nlohmann::json groups = nlohmann::json::object();  // group -> ViewAgreement JSON + frames
  ViewAgreement all;
  int64_t views = 0;
};
StatusOr<StoreComparison> CompareRenderStores(const std::string& a, const std::string& b);

}  // namespace vrg
