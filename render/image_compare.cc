#include "render/image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "render/render_group.h"
#include "render/render_store_layout.h"
#include "zarr/zarr_store.h"

namespace vrg {

void ViewAgreement::Add(const ViewAgreement& o) {
  pixels += o.pixels, same_mask += o.same_mask, compared += o.compared;
  depth_within += o.depth_within, nocs_sum += o.nocs_sum, rgb_sq += o.rgb_sq;
}

double ViewAgreement::psnr_db() const {
  const double mse = pixels ? rgb_sq / (3.0 * pixels) : 0;
  return mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99;
}

nlohmann::json ViewAgreement::ToJson() const {
  return {{"mask_agreement", mask()},
          {"depth_within_1mm", depth_1mm()},
          {"nocs_mean_difference", nocs_mean()},
          {"rgb_psnr_db", psnr_db()},
          {"pixels", pixels},
          {"compared_garment_pixels", compared}};
}

ViewAgreement CompareViews(const ViewImages& a, const ViewImages& b) {
  ViewAgreement r;
  const int w = a.width, h = a.height;
  r.pixels = static_cast<int64_t>(w) * h;
  for (int64_t i = 0; i < r.pixels; ++i) {
    r.same_mask += a.mask[i] == b.mask[i];
    for (int c = 0; c < 3; ++c) {
      const double d = double(a.rgb[3 * i + c]) - b.rgb[3 * i + c];
      r.rgb_sq += d * d;
    }
  }
  // Garment pixels away from either silhouette (a one-pixel erosion of both masks).
  auto garment = [&](int x, int y) {
    const size_t j = static_cast<size_t>(y) * w + x;
    return a.mask[j] == kMaskGarment && b.mask[j] == kMaskGarment;
  };
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      bool inner = true;
      for (int dy = -1; dy <= 1 && inner; ++dy)
        for (int dx = -1; dx <= 1 && inner; ++dx) inner = garment(x + dx, y + dy);
      if (!inner) continue;
      const size_t i = static_cast<size_t>(y) * w + x;
      ++r.compared;
      r.depth_within += std::abs(a.depth[i] - b.depth[i]) <= 0.001f;
      const Vec3f na = a.Nocs(i), nb = b.Nocs(i);
      r.nocs_sum += (std::abs(na.x - nb.x) + std::abs(na.y - nb.y) + std::abs(na.z - nb.z)) / 3;
    }
  }
  return r;
}

namespace {

Status CompareGroup(const ZarrStore& a, const ZarrStore& b, const std::string& g,
                    StoreComparison* out) {
  VRG_ASSIGN_OR_RETURN(const nlohmann::json ja, a.ReadAttributes(g));
  VRG_ASSIGN_OR_RETURN(const nlohmann::json jb, b.ReadAttributes(g));
  if (ja.value("source_frame_indices", nlohmann::json()) !=
          jb.value("source_frame_indices", nlohmann::json()) ||
      ja.value("views", 0) != jb.value("views", 0))
    return Status::InvalidArgument(g + ": the stores rendered other frames or views of it");
  VRG_ASSIGN_OR_RETURN(const RenderGroup ga, RenderGroup::Open(a, g, ja));
  VRG_ASSIGN_OR_RETURN(const RenderGroup gb, RenderGroup::Open(b, g, jb));
  const int64_t frames = ga.dims().frames, views = ga.dims().views;
  ViewAgreement group;
  ViewImages va, vb;
  for (int64_t k = 0; k < frames; ++k) {
    for (int64_t v = 0; v < views; ++v) {
      VRG_RETURN_IF_ERROR(ReadRenderedView(ga, k, v, &va));
      VRG_RETURN_IF_ERROR(ReadRenderedView(gb, k, v, &vb));
      if (va.width != vb.width || va.height != vb.height)
        return Status::InvalidArgument(g + ": the stores' images differ in size");
      group.Add(CompareViews(va, vb));
      ++out->views;
    }
  }
  nlohmann::json j = group.ToJson();
  j["frames"] = frames;
  out->groups[g] = j;
  out->all.Add(group);
  return Status::Ok();
}

}  // namespace

StatusOr<StoreComparison> CompareRenderStores(const std::string& path_a,
                                              const std::string& path_b) {
  for (const std::string& p : {path_a, path_b}) {
    if (!std::filesystem::is_directory(p)) return Status::NotFound(p + ": no such render store");
  }
  VRG_ASSIGN_OR_RETURN(const ZarrStore a, ZarrStore::Open(path_a));
  VRG_ASSIGN_OR_RETURN(const ZarrStore b, ZarrStore::Open(path_b));
  StoreComparison out;
  const std::vector<std::string> gb = RenderGroups(b);
  for (const std::string& g : RenderGroups(a)) {
    if (!std::binary_search(gb.begin(), gb.end(), g)) continue;
    VRG_RETURN_IF_ERROR(CompareGroup(a, b, g, &out));
  }
  if (out.groups.empty())
    return Status::InvalidArgument(path_a + " and " + path_b + " share no rendered recording");
  return out;
}

}  // namespace vrg
