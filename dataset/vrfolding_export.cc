#include "dataset/vrfolding_export.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>
#include <unordered_set>

#include "core/build_info.h"
#include "core/file_util.h"
#include "core/options.h"
#include "core/random.h"
#include "core/time.h"
#include "dataset/vrfolding_layout.h"
#include "dataset/winding_number.h"
#include "recording/recording_header.h"
#include "render/render_group.h"
#include "render/render_store_layout.h"
#include "zarr/zarr_store.h"

namespace vrg {

Status ExportOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOption(points > 0, "ExportOptions.points", "must be > 0"));
  VRG_RETURN_IF_ERROR(CheckOption(min_garment_points >= 0 && min_voxels >= 0,
                                  "ExportOptions.min_garment_points", "must be >= 0"));
  VRG_RETURN_IF_ERROR(CheckOption(voxel_m > 0, "ExportOptions.voxel_m", "must be > 0"));
  return CheckOption(volume_size >= 2 && volume_size <= 512, "ExportOptions.volume_size",
                     "must be in [2, 512]");
}

namespace {

namespace fs = std::filesystem;

struct Episode {
  std::string store, group, episode_id, category, garment_hash;
  nlohmann::json attrs;
  std::string instance_id, video_id;
};

std::string Pad(int64_t v, int width) {
  std::string s = std::to_string(v);
  return std::string(width > static_cast<int>(s.size()) ? width - s.size() : 0, '0') + s;
}

// Writes `data` as a one-chunk array.
template <typename T>
Status Put(const ZarrStore& s, const std::string& name, std::vector<int64_t> shape, ZarrDtype dt,
           const T* data, size_t count, nlohmann::json fill = 0) {
  return s.WriteArray(name, shape, dt, data, count * sizeof(T), fill);
}

// Writes one array of sample group `sg` with the layout's name and dtype.
template <typename T>
Status PutSample(const ZarrStore& s, const std::string& sg, SampleArray id,
                 std::vector<int64_t> shape, const T* data, size_t count) {
  return Put(s, sg + "/" + SampleArrayName(id), std::move(shape), SampleArrayInfoOf(id).dtype, data,
             count);
}

// Swaps `tmp` into `out` (RENAME_EXCHANGE when `out` exists), then removes the old one.
Status Publish(const std::string& tmp, const std::string& out) {
  std::error_code ec;
  if (!fs::exists(out)) {
    if (std::rename(tmp.c_str(), out.c_str()) != 0)
      return Status::IoError(out +
                             ": cannot move the new dataset into place: " + std::strerror(errno));
    return Status::Ok();
  }
#ifdef RENAME_EXCHANGE
  if (renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, out.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(tmp, ec);
    return Status::Ok();
  }
#endif
  const std::string old = out + ".old-" + std::to_string(getpid());
  if (std::rename(out.c_str(), old.c_str()) != 0 || std::rename(tmp.c_str(), out.c_str()) != 0)
    return Status::IoError(out + ": cannot replace the dataset: " + std::strerror(errno));
  fs::remove_all(old, ec);
  return Status::Ok();
}

// A render group's episode from its attributes, every field that becomes a path or a name checked:
// the category must be a VR-Folding name, the episode id a safe name ([A-Za-z0-9_-]{1,96}).
StatusOr<Episode> EpisodeFromAttributes(const std::string& store, const std::string& group,
                                        const nlohmann::json& attrs) {
  const std::string file = store + "/" + group + "/.zattrs";
  auto string_field = [&](const nlohmann::json& o, const char* key, const std::string& fallback,
                          std::string* out) -> Status {
    if (!o.contains(key)) {
      *out = fallback;
      return Status::Ok();
    }
    if (!o[key].is_string())
      return Status::AtField(StatusCode::kDataLoss, file, key, "expected a string");
    *out = o[key].get<std::string>();
    return Status::Ok();
  };
  Episode ep;
  ep.store = store;
  ep.group = group;
  ep.attrs = attrs;
  VRG_RETURN_IF_ERROR(string_field(attrs, "category", "", &ep.category));
  if (!ParseCategory(ep.category))
    return Status::AtField(
        StatusCode::kDataLoss, file, "category",
        "\"" + ep.category.substr(0, 64) + "\" is not one of Tshirt, Trousers, Top, Skirt");
  VRG_RETURN_IF_ERROR(string_field(attrs, "episode_id", group, &ep.episode_id));
  if (!IsSafeName(ep.episode_id))
    return Status::AtField(StatusCode::kDataLoss, file, "episode_id",
                           "not a safe name ([A-Za-z0-9_-]{1,96})");
  std::string shape;
  VRG_RETURN_IF_ERROR(string_field(attrs, "nocs_shape", "flat", &shape));
  if (!ParseNocsShape(shape))
    return Status::AtField(StatusCode::kDataLoss, file, "nocs_shape", "expected worn or flat");
  const nlohmann::json settings = attrs.value("settings", nlohmann::json::object());
  if (!settings.is_object())
    return Status::AtField(StatusCode::kDataLoss, file, "settings", "expected an object");
  VRG_RETURN_IF_ERROR(string_field(settings, "recording_garment_hash", "", &ep.garment_hash));
  if (attrs.contains("video_key") && !attrs["video_key"].is_number_unsigned())
    return Status::AtField(StatusCode::kDataLoss, file, "video_key",
                           "expected an unsigned integer");
  const nlohmann::json views = attrs.value("views", nlohmann::json(4));
  if (!views.is_number_integer() || views.get<int64_t>() < 1 || views.get<int64_t>() > 64)
    return Status::AtField(StatusCode::kDataLoss, file, "views", "expected an integer in [1, 64]");
  return ep;
}

// Every complete render group of every store, sorted by category, then episode id.
StatusOr<std::vector<Episode>> ListEpisodes(const std::vector<std::string>& stores) {
  std::vector<Episode> episodes;
  for (const std::string& store_path : stores) {
    VRG_ASSIGN_OR_RETURN(const ZarrStore store, ZarrStore::Open(store_path, false));
    std::error_code ec;
    std::vector<std::string> groups;
    for (const auto& e : fs::directory_iterator(store_path, ec)) {
      if (e.is_directory()) groups.push_back(e.path().filename().string());
    }
    if (ec) return Status::IoError(store_path + ": cannot list: " + ec.message());
    std::sort(groups.begin(), groups.end());
    for (const std::string& g : groups) {
      VRG_ASSIGN_OR_RETURN(const nlohmann::json attrs, store.ReadAttributes(g));
      if (!attrs.is_object() || !attrs.contains("schema") || attrs["schema"] != "vrg.render/1")
        continue;
      if (attrs.value("complete", nlohmann::json(false)) != true) {
        return Status(
            StatusCode::kFailedPrecondition,
            store_path + "/" + g +
                ": the render is not complete; run `vrgarment render` again to finish it");
      }
      VRG_ASSIGN_OR_RETURN(Episode ep, EpisodeFromAttributes(store_path, g, attrs));
      episodes.push_back(ep);
    }
  }
  if (episodes.empty())
    return Status::InvalidArgument("export: no complete render groups in the given stores");
  std::sort(episodes.begin(), episodes.end(), [](const Episode& a, const Episode& b) {
    return a.category != b.category ? a.category < b.category : a.episode_id < b.episode_id;
  });
  return episodes;
}

// Instance ids (one per garment hash) and video ids (one per episode), numbered per category.
void AssignIds(std::vector<Episode>* episodes) {
  std::map<std::string, std::map<std::string, std::string>> instance_of;  // category -> hash -> id
  std::map<std::string, int64_t> videos;
  for (Episode& ep : *episodes) {
    auto& inst = instance_of[ep.category];
    if (!inst.count(ep.garment_hash))
      inst[ep.garment_hash] = Pad(static_cast<int64_t>(inst.size()), 5);
    ep.instance_id = inst[ep.garment_hash];
    ep.video_id = Pad(videos[ep.category]++, 6);
  }
}

using Box = std::array<Vec3d, 2>;  // min, max

void Extend(Box* bx, const Vec3d& mn, const Vec3d& mx) {
  (*bx)[0] = {std::min((*bx)[0].x, mn.x), std::min((*bx)[0].y, mn.y), std::min((*bx)[0].z, mn.z)};
  (*bx)[1] = {std::max((*bx)[1].x, mx.x), std::max((*bx)[1].y, mx.y), std::max((*bx)[1].z, mx.z)};
}

// What the export accumulates over the episodes.
struct ExportState {
  ExportReport report;
  std::map<std::string, Box> canon_box, task_box;  // per category
  std::set<std::pair<std::string, std::string>> volumes_done;
  // Per category: its NOCS shape ("worn" or "flat") and the first episode that had it.
  std::map<std::string, std::pair<std::string, std::string>> nocs_shape;
  nlohmann::json video_map = nlohmann::json::object(), instance_map = nlohmann::json::object();
};

// One render group's source: the group, and its constant mesh.
struct Source {
  const Episode* ep = nullptr;
  RenderGroup group;
  std::vector<int32_t> faces;
  std::vector<float> mesh_nocs;
  int64_t N = 0, T = 0;
  const RenderStoreDims& dims() const { return group.dims(); }
  StatusOr<ZarrArraySpec> Spec(RenderArray id) const { return group.Spec(id); }
  StatusOr<std::string> Whole(RenderArray id, const ZarrArraySpec& s) const {
    return group.Whole(id, s);
  }
  StatusOr<std::string> Frame(RenderArray id, const ZarrArraySpec& s, int64_t k) const {
    return group.Frame(id, s, k);
  }
};

StatusOr<Source> OpenSource(const Episode& ep) {
  VRG_ASSIGN_OR_RETURN(ZarrStore store, ZarrStore::Open(ep.store, false));
  VRG_ASSIGN_OR_RETURN(RenderGroup group, RenderGroup::Open(store, ep.group, ep.attrs));
  Source src{&ep, std::move(group), {}, {}, 0, 0};
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec faces_spec, src.Spec(RenderArray::kFaces));
  VRG_ASSIGN_OR_RETURN(const std::string faces_bytes, src.Whole(RenderArray::kFaces, faces_spec));
  src.faces = ChunkValues<int32_t>(faces_bytes);
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec nocs_spec, src.Spec(RenderArray::kMeshNocs));
  VRG_ASSIGN_OR_RETURN(const std::string nocs_bytes, src.Whole(RenderArray::kMeshNocs, nocs_spec));
  src.mesh_nocs = ChunkValues<float>(nocs_bytes);
  src.N = nocs_spec.shape[0], src.T = faces_spec.shape[0];
  for (size_t i = 0; i < src.faces.size(); ++i) {
    if (src.faces[i] < 0 || src.faces[i] >= src.N)
      return Status::DataLoss(src.group.Path(RenderArray::kFaces) + ": triangle " +
                              std::to_string(i / 3) + " refers to vertex " +
                              std::to_string(src.faces[i]) + " of " + std::to_string(src.N));
  }
  return src;
}

// The box the NOCS is normalised by (canonical frame, metres): D_nocs inverts it. Older stores
// lack the attribute: then the cube with the same centre and scale, derived from the rest mesh
// and its NOCS (nocs = (rest - centre) / max_edge + 0.5).
StatusOr<Box> CanonicalBox(const Source& src) {
  const nlohmann::json& attrs = src.ep->attrs;
  if (attrs.contains("canonical_box")) {
    const nlohmann::json& cb = attrs["canonical_box"];
    Box box;
    for (int side = 0; side < 2; ++side) {
      const char* key = side == 0 ? "min" : "max";
      const nlohmann::json* v = cb.is_object() && cb.contains(key) ? &cb[key] : nullptr;
      if (!v || !v->is_array() || v->size() != 3 || !(*v)[0].is_number() || !(*v)[1].is_number() ||
          !(*v)[2].is_number())
        return Status::AtField(StatusCode::kDataLoss,
                               src.ep->store + "/" + src.ep->group + "/.zattrs",
                               std::string("canonical_box.") + key, "expected 3 numbers");
      box[side] = Vec3d((*v)[0].get<double>(), (*v)[1].get<double>(), (*v)[2].get<double>());
    }
    const Vec3d size = box[1] - box[0];
    if (!(size.x > 0 && size.y > 0 && size.z > 0) || !std::isfinite(size.x + size.y + size.z))
      return Status::AtField(StatusCode::kDataLoss,
                             src.ep->store + "/" + src.ep->group + "/.zattrs", "canonical_box",
                             "min must lie below max, finite");
    return box;
  }
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec rest_spec, src.Spec(RenderArray::kMeshRest));
  VRG_ASSIGN_OR_RETURN(const std::string rest_b, src.Whole(RenderArray::kMeshRest, rest_spec));
  const std::vector<float> rest = ChunkValues<float>(rest_b);
  const std::vector<float>& mesh_nocs = src.mesh_nocs;
  int64_t far = 0;
  double best = 0;
  for (int64_t i = 1; i < src.N; ++i) {
    const double d =
        std::hypot(rest[3 * i] - rest[0], rest[3 * i + 1] - rest[1], rest[3 * i + 2] - rest[2]);
    if (d > best) best = d, far = i;
  }
  const double dn =
      std::hypot(mesh_nocs[3 * far] - mesh_nocs[0], mesh_nocs[3 * far + 1] - mesh_nocs[1],
                 mesh_nocs[3 * far + 2] - mesh_nocs[2]);
  const double edge = dn > 0 ? best / dn : 1;
  const Vec3d c(rest[0] - (mesh_nocs[0] - 0.5) * edge, rest[1] - (mesh_nocs[1] - 0.5) * edge,
                rest[2] - (mesh_nocs[2] - 0.5) * edge);
  return Box{c - Vec3d(edge, edge, edge) * 0.5, c + Vec3d(edge, edge, edge) * 0.5};
}

// The instance's winding-number volume, once per instance.
Status WriteVolume(const ZarrStore& ds, const Source& src, const ExportOptions& o,
                   ExportState* st) {
  const Episode& ep = *src.ep;
  const std::string& cat = ep.category;
  if (st->volumes_done.count({cat, ep.instance_id})) return Status::Ok();
  st->volumes_done.insert({cat, ep.instance_id});
  std::vector<Vec3d> v;
  for (int64_t i = 0; i < src.N; ++i)
    v.push_back({src.mesh_nocs[3 * i], src.mesh_nocs[3 * i + 1], src.mesh_nocs[3 * i + 2]});
  std::vector<std::array<int32_t, 3>> f;
  for (int64_t t = 0; t < src.T; ++t)
    f.push_back({src.faces[3 * t], src.faces[3 * t + 1], src.faces[3 * t + 2]});
  const WindingNumber wn(std::move(v), std::move(f));
  const std::vector<float> field = WindingNumberGrid(wn, o.volume_size);
  std::vector<uint16_t> half(field.size());
  FloatsToHalves(field.data(), field.size(), half.data());
  const std::string ig = cat + "/instances/" + ep.instance_id;
  VRG_RETURN_IF_ERROR(ds.CreateGroup(ig, nlohmann::json{{"garment_hash", ep.garment_hash}}));
  VRG_RETURN_IF_ERROR(ds.CreateGroup(ig + "/volume", nullptr));
  VRG_RETURN_IF_ERROR(ds.CreateGroup(ig + "/" + kVolumeField, nullptr));
  const int64_t n = o.volume_size;
  VRG_RETURN_IF_ERROR(Put(ds, ig + "/" + kVolumeField + "/" + std::to_string(n), {n, n, n},
                          ZarrDtype::kF2, half.data(), half.size()));
  ++st->report.instances_per_category[cat];
  st->instance_map[cat][ep.instance_id] = {{"garment_hash", ep.garment_hash},
                                           {"first_episode", ep.episode_id}};
  return Status::Ok();
}

// The specs of the per-frame arrays the export reads.
struct FrameSpecs {
  ZarrArraySpec points, nocs, rgb, cls, view, count, verts, grip, hand, frame_index;
};

StatusOr<FrameSpecs> ReadFrameSpecs(const Source& src) {
  FrameSpecs f;
  VRG_ASSIGN_OR_RETURN(f.points, src.Spec(RenderArray::kPoints));
  VRG_ASSIGN_OR_RETURN(f.nocs, src.Spec(RenderArray::kPointNocs));
  VRG_ASSIGN_OR_RETURN(f.rgb, src.Spec(RenderArray::kPointRgb));
  VRG_ASSIGN_OR_RETURN(f.cls, src.Spec(RenderArray::kPointCls));
  VRG_ASSIGN_OR_RETURN(f.view, src.Spec(RenderArray::kPointView));
  VRG_ASSIGN_OR_RETURN(f.count, src.Spec(RenderArray::kPointCount));
  VRG_ASSIGN_OR_RETURN(f.verts, src.Spec(RenderArray::kVerts));
  VRG_ASSIGN_OR_RETURN(f.grip, src.Spec(RenderArray::kGrip));
  VRG_ASSIGN_OR_RETURN(f.hand, src.Spec(RenderArray::kHandPose));
  VRG_ASSIGN_OR_RETURN(f.frame_index, src.Spec(RenderArray::kFrameIndex));
  return f;
}

// One frame's point cloud, subsampled as the sample stores it.
struct SampleCloud {
  std::vector<uint16_t> point, nocs;  // float16, 3 per point
  std::vector<uint8_t> rgb, cls;
  std::vector<int64_t> sizes;  // points per view
};

// The first `count` valid points, subsampled to `o.points` when there are more (deterministic per
// video and frame), in view order.
std::vector<int32_t> KeptPoints(int32_t count, const ExportOptions& o, uint64_t video_key,
                                int64_t k) {
  std::vector<int32_t> keep(count);
  for (int32_t i = 0; i < count; ++i) keep[i] = i;
  if (count > o.points) {
    Rng rng = Rng(o.seed ^ video_key).Fork(static_cast<uint64_t>(k));
    for (int32_t i = 0; i < o.points; ++i) {
      const int32_t j = i + static_cast<int32_t>(rng.UniformInt(static_cast<uint64_t>(count - i)));
      std::swap(keep[i], keep[j]);
    }
    keep.resize(o.points);
    std::sort(keep.begin(), keep.end());
  }
  return keep;
}

StatusOr<SampleCloud> ReadCloud(const Source& src, const FrameSpecs& fs, int64_t k, int64_t V,
                                const ExportOptions& o) {
  VRG_ASSIGN_OR_RETURN(const std::string count_b, src.Frame(RenderArray::kPointCount, fs.count, k));
  const int32_t count = ChunkValues<int32_t>(count_b)[0];
  if (count < 0 || count > src.dims().points)
    return Status::DataLoss(src.group.store().path() + "/" + src.group.name() + "/" +
                            RenderArrayName(RenderArray::kPointCount) + ": frame " +
                            std::to_string(k) + " has " + std::to_string(count) +
                            " points, the capacity is " + std::to_string(src.dims().points));
  VRG_ASSIGN_OR_RETURN(const std::string pts_b, src.Frame(RenderArray::kPoints, fs.points, k));
  VRG_ASSIGN_OR_RETURN(const std::string pn_b, src.Frame(RenderArray::kPointNocs, fs.nocs, k));
  VRG_ASSIGN_OR_RETURN(const std::string prgb_b, src.Frame(RenderArray::kPointRgb, fs.rgb, k));
  VRG_ASSIGN_OR_RETURN(const std::string pcls_b, src.Frame(RenderArray::kPointCls, fs.cls, k));
  VRG_ASSIGN_OR_RETURN(const std::string pview_b, src.Frame(RenderArray::kPointView, fs.view, k));
  const std::vector<float> pts = ChunkValues<float>(pts_b);
  const std::vector<uint16_t> pn = ChunkValues<uint16_t>(pn_b);
  const std::vector<uint8_t> prgb = ChunkValues<uint8_t>(prgb_b),
                             pcls = ChunkValues<uint8_t>(pcls_b),
                             pview = ChunkValues<uint8_t>(pview_b);
  const std::vector<int32_t> keep =
      KeptPoints(count, o, src.ep->attrs.value("video_key", uint64_t{0}), k);
  const size_t n = keep.size();
  SampleCloud c;
  c.point.resize(3 * n), c.nocs.resize(3 * n), c.rgb.resize(3 * n), c.cls.resize(n);
  c.sizes.assign(static_cast<size_t>(V), 0);
  std::vector<float> f32(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const int32_t s = keep[i];
    for (int ch = 0; ch < 3; ++ch) {
      f32[3 * i + ch] = pts[3 * s + ch];
      c.nocs[3 * i + ch] = pn[3 * s + ch];
      c.rgb[3 * i + ch] = prgb[3 * s + ch];
    }
    c.cls[i] = pcls[s];
    if (pview[s] < V) ++c.sizes[pview[s]];
  }
  FloatsToHalves(f32.data(), f32.size(), c.point.data());
  return c;
}

// The sample's point cloud, GT mesh (extending the category's task-space box), grasped ids and
// hand poses.
Status WriteSample(const ZarrStore& ds, const std::string& sg, const Source& src,
                   const FrameSpecs& fs, int64_t k, const SampleCloud& c, Box* task_box) {
  const int64_t ni = static_cast<int64_t>(c.cls.size()), V = static_cast<int64_t>(c.sizes.size());
  const int64_t N = src.N, T = src.T;
  VRG_RETURN_IF_ERROR(
      PutSample(ds, sg, SampleArray::kPoint, {ni, 3}, c.point.data(), c.point.size()));
  VRG_RETURN_IF_ERROR(PutSample(ds, sg, SampleArray::kNocs, {ni, 3}, c.nocs.data(), c.nocs.size()));
  VRG_RETURN_IF_ERROR(PutSample(ds, sg, SampleArray::kRgb, {ni, 3}, c.rgb.data(), c.rgb.size()));
  VRG_RETURN_IF_ERROR(PutSample(ds, sg, SampleArray::kCls, {ni}, c.cls.data(), c.cls.size()));
  VRG_RETURN_IF_ERROR(PutSample(ds, sg, SampleArray::kSizes, {V}, c.sizes.data(), c.sizes.size()));
  VRG_ASSIGN_OR_RETURN(const std::string verts_b, src.Frame(RenderArray::kVerts, fs.verts, k));
  const std::vector<float> verts = ChunkValues<float>(verts_b);
  for (int64_t i = 0; i < N; ++i) {
    const Vec3d p(verts[3 * i], verts[3 * i + 1], verts[3 * i + 2]);
    Extend(task_box, p, p);
  }
  VRG_RETURN_IF_ERROR(
      PutSample(ds, sg, SampleArray::kClothVerts, {N, 3}, verts.data(), verts.size()));
  VRG_RETURN_IF_ERROR(PutSample(ds, sg, SampleArray::kClothNocsVerts, {N, 3}, src.mesh_nocs.data(),
                                src.mesh_nocs.size()));
  VRG_RETURN_IF_ERROR(
      PutSample(ds, sg, SampleArray::kClothFaces, {T, 3}, src.faces.data(), src.faces.size()));
  VRG_ASSIGN_OR_RETURN(const std::string grip_b, src.Frame(RenderArray::kGrip, fs.grip, k));
  const std::vector<int32_t> grip = ChunkValues<int32_t>(grip_b);
  for (int hnd = 0; hnd < 2; ++hnd) {
    std::vector<int32_t> ids;
    for (int j = 0; j < 8; ++j) {
      if (grip[hnd * 8 + j] >= 0) ids.push_back(grip[hnd * 8 + j]);
    }
    if (ids.empty()) ids.push_back(-1);
    VRG_RETURN_IF_ERROR(PutSample(ds, sg,
                                  hnd == 0 ? SampleArray::kLeftGrip : SampleArray::kRightGrip,
                                  {static_cast<int64_t>(ids.size())}, ids.data(), ids.size()));
  }
  VRG_ASSIGN_OR_RETURN(const std::string hand_b, src.Frame(RenderArray::kHandPose, fs.hand, k));
  const std::vector<float> hand = ChunkValues<float>(hand_b);
  for (int hnd = 0; hnd < 2; ++hnd) {
    std::vector<float> pos, rot;
    for (int j = 0; j < 26; ++j) {
      const float* q = &hand[(hnd * 26 + j) * 8];
      pos.insert(pos.end(), q, q + 3);
      rot.insert(rot.end(), q + 3, q + 7);
    }
    VRG_RETURN_IF_ERROR(PutSample(ds, sg,
                                  hnd == 0 ? SampleArray::kLeftHandPos : SampleArray::kRightHandPos,
                                  {26, 3}, pos.data(), pos.size()));
    VRG_RETURN_IF_ERROR(PutSample(ds, sg,
                                  hnd == 0 ? SampleArray::kLeftHandRot : SampleArray::kRightHandRot,
                                  {26, 4}, rot.data(), rot.size()));
  }
  return Status::Ok();
}

// Frame k of an episode: a sample when it meets the loader's constraints, else listed as dropped.
Status ExportFrame(const ZarrStore& ds, const Source& src, const FrameSpecs& fs, int64_t k,
                   int64_t V, const ExportOptions& o, ExportState* st) {
  const Episode& ep = *src.ep;
  const std::string& cat = ep.category;
  VRG_ASSIGN_OR_RETURN(const SampleCloud c, ReadCloud(src, fs, k, V, o));
  // The loader's constraints, on the stored (float16) garment points.
  const LoaderCounts counts =
      CountLoaderPoints(c.point.data(), c.cls.data(), c.cls.size(), o.voxel_m);
  const int64_t garment = counts.garment_points, voxel_count = counts.voxels;
  VRG_ASSIGN_OR_RETURN(const std::string fi_b,
                       src.Frame(RenderArray::kFrameIndex, fs.frame_index, k));
  const int32_t source_frame = ChunkValues<int32_t>(fi_b)[0];
  if (garment < o.min_garment_points || voxel_count < o.min_voxels) {
    st->report.dropped.push_back(
        ep.episode_id + " frame " + std::to_string(source_frame) + ": " + std::to_string(garment) +
        " garment points in " + std::to_string(voxel_count) + " voxels (the loader needs " +
        std::to_string(o.min_garment_points) + " and " + std::to_string(o.min_voxels) + ")");
    return Status::Ok();
  }
  const std::string key = ep.instance_id + "_" + cat + "_" + ep.video_id + "_" + Pad(k, 6);
  const std::string sg = cat + "/samples/" + key;
  VRG_RETURN_IF_ERROR(ds.CreateGroup(sg, nlohmann::json{{"video_id", ep.video_id},
                                                        {"instance_id", ep.instance_id},
                                                        {"sample_id", key},
                                                        {"garment_name", cat},
                                                        {"scale", 1.0},
                                                        {"source_episode_id", ep.episode_id},
                                                        {"source_frame_index", source_frame}}));
  for (const char* sub : {"point_cloud", "mesh", "grip_vertex_id", "hand_pose"})
    VRG_RETURN_IF_ERROR(ds.CreateGroup(sg + "/" + sub, nullptr));
  VRG_RETURN_IF_ERROR(WriteSample(ds, sg, src, fs, k, c, &st->task_box[cat]));
  ++st->report.frames_per_category[cat];
  ++st->report.frames;
  return Status::Ok();
}

// One episode: its category's groups (first time), canonical box, volume, video entry, frames.
Status ExportEpisode(const ZarrStore& ds, const Episode& ep, const ExportOptions& o,
                     ProgressReporter* progress, ExportState* st) {
  const std::string& cat = ep.category;
  // Stores rendered before worn shapes existed carry flat NOCS and no attribute.
  const std::string shape = ep.attrs.value("nocs_shape", std::string("flat"));
  const auto it = st->nocs_shape.emplace(cat, std::make_pair(shape, ep.episode_id)).first;
  if (it->second.first != shape) {
    return Status(StatusCode::kFailedPrecondition,
                  "export: " + cat + " mixes NOCS definitions: episode " + it->second.second +
                      " has " + it->second.first + " NOCS, " + ep.store + "/" + ep.group + " has " +
                      shape + " NOCS; export them into separate datasets");
  }
  if (!st->report.videos_per_category.count(cat)) {
    VRG_RETURN_IF_ERROR(ds.CreateGroup(cat, nlohmann::json{{"nocs_shape", shape}}));
    VRG_RETURN_IF_ERROR(ds.CreateGroup(cat + "/samples", nullptr));
    VRG_RETURN_IF_ERROR(ds.CreateGroup(cat + "/instances", nullptr));
    VRG_RETURN_IF_ERROR(ds.CreateGroup(cat + "/summary", nullptr));
    st->canon_box[cat] = {Vec3d(INFINITY, INFINITY, INFINITY),
                          Vec3d(-INFINITY, -INFINITY, -INFINITY)};
    st->task_box[cat] = st->canon_box[cat];
  }
  ++st->report.videos_per_category[cat];
  VRG_ASSIGN_OR_RETURN(const Source src, OpenSource(ep));
  VRG_ASSIGN_OR_RETURN(const Box box, CanonicalBox(src));
  Extend(&st->canon_box[cat], box[0], box[1]);
  VRG_RETURN_IF_ERROR(WriteVolume(ds, src, o, st));
  st->video_map[cat][ep.video_id] = {
      {"episode_id", ep.episode_id},
      {"instance_id", ep.instance_id},
      {"store", ep.store},
      {"recording", ep.attrs.value("recording", nlohmann::json(""))}};
  VRG_ASSIGN_OR_RETURN(const FrameSpecs fs, ReadFrameSpecs(src));
  const int64_t F = fs.points.shape[0], V = ep.attrs.value("views", int64_t{4});
  for (int64_t k = 0; k < F; ++k) {
    VRG_RETURN_IF_ERROR(ExportFrame(ds, src, fs, k, V, o, st));
    if (progress) progress->Advance();
  }
  return Status::Ok();
}

// Category -> "worn" or "flat": the shape each category's NOCS is defined on.
nlohmann::json NocsShapes(const ExportState& st) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [cat, shape] : st.nocs_shape) j[cat] = shape.first;
  return j;
}

// Each category's canonical and task-space boxes over all its instances and frames.
Status WriteSummaries(const ZarrStore& ds, const ExportState& st) {
  auto floats = [](const Box& bx) {
    return std::array<float, 6>{static_cast<float>(bx[0].x), static_cast<float>(bx[0].y),
                                static_cast<float>(bx[0].z), static_cast<float>(bx[1].x),
                                static_cast<float>(bx[1].y), static_cast<float>(bx[1].z)};
  };
  for (const auto& [cat, bx] : st.canon_box) {
    const std::array<float, 6> c = floats(bx), t = floats(st.task_box.at(cat));
    VRG_RETURN_IF_ERROR(
        Put(ds, cat + "/" + kCanonicalBoxUnion, {2, 3}, ZarrDtype::kF4, c.data(), 6));
    VRG_RETURN_IF_ERROR(Put(ds, cat + "/" + kTaskBoxUnion, {2, 3}, ZarrDtype::kF4, t.data(), 6));
  }
  return Status::Ok();
}

}  // namespace

StatusOr<ExportReport> ExportVrFolding(const std::vector<std::string>& stores,
                                       const std::string& out, const ExportOptions& o,
                                       ProgressReporter* progress) {
  VRG_RETURN_IF_ERROR(o.Check());
  const int64_t wall_start = MonotonicNowNs();
  VRG_ASSIGN_OR_RETURN(std::vector<Episode> episodes, ListEpisodes(stores));
  AssignIds(&episodes);
  const std::string tmp = out + ".tmp-" + std::to_string(getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  VRG_ASSIGN_OR_RETURN(const ZarrStore ds, ZarrStore::Open(tmp));
  ExportState st;
  for (const Episode& ep : episodes) VRG_RETURN_IF_ERROR(ExportEpisode(ds, ep, o, progress, &st));
  VRG_RETURN_IF_ERROR(WriteSummaries(ds, st));
  const BuildInfo& b = GetBuildInfo();
  VRG_RETURN_IF_ERROR(
      ds.WriteAttributes("", {{"schema", "vrg.vrfolding/1"},
                              {"software", {{"version", b.version}, {"git_hash", b.git_hash}}},
                              {"videos", st.video_map},
                              {"instances", st.instance_map},
                              {"nocs_shape", NocsShapes(st)},
                              {"points", o.points},
                              {"seed", o.seed},
                              {"dropped_frames", st.report.dropped}}));
  VRG_RETURN_IF_ERROR(Publish(tmp, out));
  st.report.wall_s = NsToSeconds(MonotonicNowNs() - wall_start);
  st.report.bytes = DiskBytes(out);
  return st.report;
}

LoaderCounts CountLoaderPoints(const uint16_t* p, const uint8_t* cls, size_t n, double voxel_m) {
  LoaderCounts c;
  std::unordered_set<uint64_t> voxels;
  for (size_t i = 0; i < n; ++i) {
    if (cls[i] != 0) continue;
    ++c.garment_points;
    voxels.insert(CellKeyOf(
        Vec3f(HalfToFloat(p[3 * i]), HalfToFloat(p[3 * i + 1]), HalfToFloat(p[3 * i + 2])),
        voxel_m));
  }
  c.voxels = static_cast<int64_t>(voxels.size());
  return c;
}

StatusOr<std::vector<std::string>> DatasetCategories(const std::string& dataset) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dataset, ec)) {
    if (e.is_directory() && fs::exists(e.path() / "samples"))
      out.push_back(e.path().filename().string());
  }
  if (ec) return Status::NotFound(dataset + ": cannot list: " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

StatusOr<std::vector<std::string>> DatasetInstanceIds(const std::string& dataset,
                                                      const std::string& category) {
  std::set<std::string> ids;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dataset + "/" + category + "/samples", ec)) {
    const std::string key = e.path().filename().string();
    if (!key.empty() && key[0] != '.') ids.insert(key.substr(0, key.find('_')));
  }
  if (ec)
    return Status::NotFound(dataset + "/" + category + "/samples: cannot list: " + ec.message());
  return std::vector<std::string>(ids.begin(), ids.end());
}

nlohmann::json ExportReport::ToJson() const {
  return {{"frames", frames},
          {"frames_per_category", frames_per_category},
          {"videos_per_category", videos_per_category},
          {"instances_per_category", instances_per_category},
          {"dropped", dropped},
          {"wall_s", wall_s},
          {"bytes", bytes},
          {"bytes_per_frame", frames > 0 ? double(bytes) / double(frames) : 0.0}};
}

int64_t RenderedFrames(const std::vector<std::string>& stores) {
  int64_t total = 0;
  for (const std::string& store : stores) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(store, ec)) {
      StatusOr<std::string> a = ReadFileToString((e.path() / ".zattrs").string());
      if (!a.ok()) continue;
      const nlohmann::json j = nlohmann::json::parse(*a, nullptr, false);
      if (j.is_object() && j.contains("schema") && j["schema"] == "vrg.render/1" &&
          j.contains("frames") && j["frames"].is_number_integer())
        total += std::max<int64_t>(0, j["frames"].get<int64_t>());
    }
  }
  return total;
}

}  // namespace vrg
