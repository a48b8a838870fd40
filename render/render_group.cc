#include "render/render_group.h"

#include <algorithm>
#include <filesystem>

namespace vrg {

StatusOr<RenderGroup> RenderGroup::Open(const ZarrStore& store, const std::string& group,
                                        nlohmann::json attrs) {
  if (attrs.is_null()) {
    VRG_ASSIGN_OR_RETURN(attrs, store.ReadAttributes(group));
  }
  if (!attrs.is_object() || attrs.value("schema", "") != "vrg.render/1")
    return Status::AtField(StatusCode::kInvalidArgument, store.path() + "/" + group + "/.zattrs",
                           "schema", "not a render group (vrg.render/1)");
  RenderGroup g(store, group, std::move(attrs));
  VRG_RETURN_IF_ERROR(g.ReadDims());
  return g;
}

std::string RenderGroup::Path(RenderArray id) const {
  return store_.path() + "/" + name_ + "/" + RenderArrayName(id);
}

Status RenderGroup::ReadDims() {
  const std::string zattrs = store_.path() + "/" + name_ + "/.zattrs";
  auto int_attribute = [&](const char* key, int64_t lo, int64_t hi, int64_t* out) -> Status {
    const nlohmann::json& a = attrs_;
    if (!a.contains(key) || !a[key].is_number_integer() || a[key].get<int64_t>() < lo ||
        a[key].get<int64_t>() > hi)
      return Status::AtField(
          StatusCode::kDataLoss, zattrs, key,
          "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    *out = a[key].get<int64_t>();
    return Status::Ok();
  };
  RenderStoreDims& d = dims_;
  VRG_RETURN_IF_ERROR(int_attribute("frames", 0, 10000000, &d.frames));
  const nlohmann::json& src = attrs_.value("source_frame_indices", nlohmann::json());
  if (!src.is_array() || static_cast<int64_t>(src.size()) != d.frames)
    return Status::AtField(StatusCode::kDataLoss, zattrs, "source_frame_indices",
                           "must list one index per frame");
  VRG_RETURN_IF_ERROR(int_attribute("views", 1, 64, &d.views));
  VRG_RETURN_IF_ERROR(int_attribute("width", 1, 16384, &d.width));
  VRG_RETURN_IF_ERROR(int_attribute("height", 1, 16384, &d.height));
  auto first_extent = [&](RenderArray id, int64_t hi, int64_t* out) -> Status {
    const std::string name = name_ + "/" + RenderArrayName(id);
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec s, store_.ReadArraySpec(name));
    const size_t axis = RenderArrayInfoOf(id).per_frame ? 1 : 0;
    if (s.shape.size() <= axis || s.shape[axis] > hi)
      return Status::AtField(
          StatusCode::kDataLoss, store_.path() + "/" + name + "/.zarray", "shape",
          "extent " + std::to_string(axis) + " missing or above " + std::to_string(hi));
    *out = s.shape[axis];
    return Status::Ok();
  };
  VRG_RETURN_IF_ERROR(first_extent(RenderArray::kPoints, int64_t{1} << 24, &d.points));
  VRG_RETURN_IF_ERROR(first_extent(RenderArray::kMeshNocs, 1000000, &d.vertices));
  VRG_RETURN_IF_ERROR(first_extent(RenderArray::kFaces, 4000000, &d.triangles));
  return Status::Ok();
}

StatusOr<ZarrArraySpec> RenderGroup::Spec(RenderArray id) const {
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec s,
                       store_.ReadArraySpec(name_ + "/" + RenderArrayName(id)));
  VRG_RETURN_IF_ERROR(CheckRenderArraySpec(id, s, dims_, Path(id)));
  return s;
}

StatusOr<std::string> RenderGroup::Whole(RenderArray id, const ZarrArraySpec& s) const {
  return store_.ReadChunk(name_ + "/" + RenderArrayName(id), s,
                          std::vector<int64_t>(s.shape.size(), 0));
}

StatusOr<std::string> RenderGroup::Frame(RenderArray id, const ZarrArraySpec& s, int64_t k,
                                         int64_t view) const {
  if (k < 0 || k >= dims_.frames)
    return Status::InvalidArgument(Path(id) + ": frame " + std::to_string(k) + " of " +
                                   std::to_string(dims_.frames));
  std::vector<int64_t> idx(s.shape.size(), 0);
  idx[0] = k;
  if (RenderArrayInfoOf(id).chunk_per_view) idx[1] = view;
  return store_.ReadChunk(name_ + "/" + RenderArrayName(id), s, idx);
}

Status ReadRenderedView(const RenderGroup& group, int64_t k, int64_t v, ViewImages* out) {
  const RenderArray ids[4] = {RenderArray::kRgb, RenderArray::kDepth, RenderArray::kMask,
                              RenderArray::kNocs};
  const RenderStoreDims& d = group.dims();
  out->Resize(static_cast<int>(d.width), static_cast<int>(d.height), /*half_nocs=*/true);
  void* dst[4] = {out->rgb.data(), out->depth.data(), out->mask.data(), out->nocs_half.data()};
  const size_t bytes[4] = {out->rgb.size(), 4 * out->depth.size(), out->mask.size(),
                           2 * out->nocs_half.size()};
  for (int i = 0; i < 4; ++i) {
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec spec, group.Spec(ids[i]));
    VRG_ASSIGN_OR_RETURN(const std::string chunk, group.Frame(ids[i], spec, k, v));
    if (chunk.size() != bytes[i])
      return Status::DataLoss(group.Path(ids[i]) + ": unexpected chunk size");
    std::memcpy(dst[i], chunk.data(), bytes[i]);
  }
  return Status::Ok();
}

std::vector<std::string> RenderGroups(const ZarrStore& store) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(store.path(), ec)) {
    if (!e.is_directory()) continue;
    StatusOr<nlohmann::json> attrs = store.ReadAttributes(e.path().filename().string());
    if (attrs.ok() && attrs->is_object() && attrs->value("schema", "") == "vrg.render/1")
      out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace vrg
