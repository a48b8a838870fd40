#include "dataset/dataset_check.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <unordered_set>

#include "core/byte_cursor.h"
#include "core/options.h"
#include "dataset/vrfolding_layout.h"
#include "zarr/zarr_store.h"

namespace vrg {
namespace {

namespace fs = std::filesystem;

bool Digits(const std::string& s, size_t n) {
  return s.size() == n &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// Reports a problem with one sample (its key) and what is wrong.
using SampleProblem = std::function<void(const std::string& key, const std::string& what)>;

std::vector<std::string> SampleKeys(const std::string& dataset, const std::string& cat) {
  std::vector<std::string> keys;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dataset + "/" + cat + "/samples", ec)) {
    const std::string k = e.path().filename().string();
    if (k[0] != '.') keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

// A key's parts: <inst 5d>_<Category>_<video 6d>_<frame 6d>; none when it is not one of `cat`.
struct SampleKey {
  std::string instance, video;
  int64_t frame = 0;
};

std::optional<SampleKey> ParseSampleKey(const std::string& key, const std::string& cat) {
  const size_t a = key.find('_'), b = key.rfind('_');
  const size_t m = b == std::string::npos ? std::string::npos : key.rfind('_', b - 1);
  if (a == std::string::npos || m == std::string::npos || m <= a || !Digits(key.substr(0, a), 5) ||
      key.substr(a + 1, m - a - 1) != cat || !Digits(key.substr(m + 1, b - m - 1), 6) ||
      !Digits(key.substr(b + 1), 6)) {
    return std::nullopt;
  }
  return SampleKey{key.substr(0, a), key.substr(m + 1, b - m - 1), std::stoll(key.substr(b + 1))};
}

// The sample's attributes as the loader reads them.
void CheckSampleAttributes(const nlohmann::json& at, const std::string& key, const SampleKey& k,
                           const SampleProblem& problem) {
  if (!at.contains("video_id") || !at["video_id"].is_string() ||
      !Digits(at["video_id"].get<std::string>(), 6) || at["video_id"] != k.video)
    problem(key, "attribute 'video_id' must be the key's 6-digit video id as a string");
  if (!at.contains("instance_id") || at["instance_id"] != k.instance)
    problem(key, "attribute 'instance_id' must be the key's instance id as a string");
  for (const char* name : {"sample_id", "garment_name", "scale"}) {
    if (!at.contains(name)) problem(key, std::string("attribute '") + name + "' missing");
  }
}

// Every array of the layout (dataset/vrfolding_layout.h) with its dtype and shape; false when
// one is missing or misshapen (its values are then not checked).
bool CheckSampleArrays(const ZarrStore& ds, const std::string& sg, const std::string& key,
                       const SampleProblem& problem) {
  bool shapes_ok = true;
  for (const SampleArrayInfo& rule : VrFoldingSampleArrays()) {
    const int64_t cols = SampleArrayColumns(rule.id);
    StatusOr<ZarrArraySpec> s = ds.ReadArraySpec(sg + "/" + rule.name);
    if (!s.ok()) {
      const bool absent = s.status().code() == StatusCode::kNotFound;
      problem(key, std::string(rule.name) + ": " + (absent ? "missing" : s.status().message()));
      shapes_ok = false;
      continue;
    }
    if (s->dtype != rule.dtype)
      problem(key, std::string(rule.name) + ": dtype " + ZarrDtypeString(s->dtype) + ", expected " +
                       ZarrDtypeString(rule.dtype));
    const bool shape_ok =
        cols < 0 ? s->shape.size() == 1 : (s->shape.size() == 2 && s->shape[1] == cols);
    if (!shape_ok) {
      problem(key, std::string(rule.name) + ": wrong shape");
      shapes_ok = false;
    } else if (s->chunks[0] != std::max<int64_t>(s->shape[0], 1)) {
      problem(key, std::string(rule.name) + ": chunks: expected one chunk holding the array");
      shapes_ok = false;
    }
  }
  return shapes_ok;
}

// Values: N points everywhere, sizes sum to N, the loader's constraints, grasped ids.
void CheckSampleValues(const ZarrStore& ds, const std::string& sg, const std::string& key,
                       const ZarrArraySpec& pts, const ExportOptions& o,
                       const SampleProblem& problem) {
  const int64_t n = pts.shape[0];
  auto path = [&](SampleArray id) { return sg + "/" + SampleArrayName(id); };
  StatusOr<ZarrArraySpec> cls_spec = ds.ReadArraySpec(path(SampleArray::kCls));
  StatusOr<ZarrArraySpec> sizes_spec = ds.ReadArraySpec(path(SampleArray::kSizes));
  StatusOr<std::string> cls = ds.ReadChunk(path(SampleArray::kCls), *cls_spec, {0});
  StatusOr<std::string> sizes = ds.ReadChunk(path(SampleArray::kSizes), *sizes_spec, {0});
  StatusOr<std::string> pb = ds.ReadChunk(path(SampleArray::kPoint), pts, {0, 0});
  if (!cls.ok() || !sizes.ok() || !pb.ok()) {
    problem(key, "point_cloud: unreadable chunk");
    return;
  }
  for (const SampleArray a : {SampleArray::kNocs, SampleArray::kRgb, SampleArray::kCls}) {
    StatusOr<ZarrArraySpec> s = ds.ReadArraySpec(path(a));
    if (s.ok() && s->shape[0] != n)
      problem(key, std::string(SampleArrayName(a)) + ": " + std::to_string(s->shape[0]) +
                       " rows, point has " + std::to_string(n));
  }
  int64_t sum = 0;
  for (size_t i = 0; i + 8 <= sizes->size(); i += 8) sum += LoadLittle<int64_t>(sizes->data() + i);
  if (sum != n)
    problem(key,
            "point_cloud/sizes: sums to " + std::to_string(sum) + ", not " + std::to_string(n));
  const size_t counted = static_cast<size_t>(std::min<int64_t>(n, cls_spec->shape[0]));
  std::vector<uint16_t> halves(3 * counted);
  std::memcpy(halves.data(), pb->data(), halves.size() * 2);
  const LoaderCounts counts = CountLoaderPoints(
      halves.data(), reinterpret_cast<const uint8_t*>(cls->data()), counted, o.voxel_m);
  if (counts.garment_points < o.min_garment_points)
    problem(key, std::to_string(counts.garment_points) +
                     " garment points (cls 0); the loader samples " +
                     std::to_string(o.min_garment_points));
  if (counts.voxels < o.min_voxels)
    problem(key, std::to_string(counts.voxels) + " distinct voxels of " +
                     std::to_string(o.voxel_m * 1000) + " mm; the loader keeps " +
                     std::to_string(o.min_voxels));
  for (const SampleArray grip : {SampleArray::kLeftGrip, SampleArray::kRightGrip}) {
    StatusOr<ZarrArraySpec> gs = ds.ReadArraySpec(path(grip));
    StatusOr<std::string> gb = ds.ReadChunk(path(grip), *gs, {0});
    if (!gb.ok()) continue;
    std::vector<int32_t> ids(gb->size() / 4);
    std::memcpy(ids.data(), gb->data(), ids.size() * 4);
    ids.resize(static_cast<size_t>(gs->shape[0]));
    const bool free_ok = ids.size() == 1 && ids[0] == -1;
    const bool held_ok = !ids.empty() && ids.size() <= 8 &&
                         std::all_of(ids.begin(), ids.end(), [](int32_t v) { return v >= 0; });
    if (!free_ok && !held_ok)
      problem(key, std::string(grip == SampleArray::kLeftGrip ? "left" : "right") +
                       "_grip_vertex_id: must be [-1] or 1-8 vertex ids");
  }
}

// The frame's ground-truth mesh (cloth_verts, cloth_faces_tri): its intersecting edges, or -1 when
// the mesh cannot be read.
int64_t CountMeshIntersections(const ZarrStore& ds, const std::string& sg) {
  auto path = [&](SampleArray id) { return sg + "/" + SampleArrayName(id); };
  StatusOr<ZarrArraySpec> vs = ds.ReadArraySpec(path(SampleArray::kClothVerts));
  StatusOr<ZarrArraySpec> fs = ds.ReadArraySpec(path(SampleArray::kClothFaces));
  if (!vs.ok() || !fs.ok() || vs->chunks != vs->shape || fs->chunks != fs->shape) return -1;
  StatusOr<std::string> vb = ds.ReadChunk(path(SampleArray::kClothVerts), *vs, {0, 0});
  StatusOr<std::string> fb = ds.ReadChunk(path(SampleArray::kClothFaces), *fs, {0, 0});
  const int64_t nv = vs->shape[0], nf = fs->shape[0];
  if (!vb.ok() || !fb.ok() || vb->size() < static_cast<size_t>(12 * nv) ||
      fb->size() < static_cast<size_t>(12 * nf))
    return -1;
  std::vector<Vec3f> x(static_cast<size_t>(nv));
  std::memcpy(x.data(), vb->data(), x.size() * 12);
  std::vector<std::array<int32_t, 3>> faces(static_cast<size_t>(nf));
  std::memcpy(faces.data(), fb->data(), faces.size() * 12);
  for (const auto& f : faces) {
    for (int32_t i : f) {
      if (i < 0 || i >= nv) return -1;
    }
  }
  return CountSelfIntersections(faces, x).intersecting_edges;
}

// The box of a sample's mesh NOCS (mesh/cloth_nocs_verts); empty when unreadable (reported by
// the array checks).
Box3d MeshNocsBox(const ZarrStore& ds, const std::string& sg) {
  const std::string path = sg + "/" + SampleArrayName(SampleArray::kClothNocsVerts);
  Box3d box;
  StatusOr<ZarrArraySpec> s = ds.ReadArraySpec(path);
  if (!s.ok() || s->shape.size() != 2 || s->shape[1] != 3 || s->chunks != s->shape) return box;
  StatusOr<std::string> b = ds.ReadChunk(path, *s, {0, 0});
  if (!b.ok() || b->size() != static_cast<size_t>(12 * s->shape[0])) return box;
  std::vector<float> v(b->size() / 4);
  std::memcpy(v.data(), b->data(), b->size());
  for (size_t i = 0; i + 2 < v.size(); i += 3) box.Extend(Vec3d(v[i], v[i + 1], v[i + 2]));
  return box;
}

// The fraction of a winding-number volume's voxels above 0.5 (inside the garment), or -1 when
// it cannot be read.
double VolumeInside(const ZarrStore& ds, const std::string& path, const ZarrArraySpec& s) {
  if (s.dtype != ZarrDtype::kF2 || s.chunks != s.shape) return -1;
  StatusOr<std::string> b = ds.ReadChunk(path, s, {0, 0, 0});
  if (!b.ok() || b->size() % 2 || b->empty()) return -1;
  const size_t n = b->size() / 2;
  int64_t inside = 0;
  for (size_t i = 0; i < n; ++i) {
    uint16_t h;
    std::memcpy(&h, b->data() + 2 * i, 2);
    inside += HalfToFloat(h) > 0.5f;
  }
  return static_cast<double>(inside) / n;
}

// Warnings for a category's NOCS axes spanning < 2 % of the largest and for empty volumes.
void WarnDegenerateNocs(const std::string& dataset, const std::string& cat,
                        const CategoryInfo& info, DatasetReport* r) {
  if (!info.nocs_extent.Empty()) {
    const Vec3d e = info.nocs_extent.Size();
    const double largest = std::max({e.x, e.y, e.z});
    for (int k = 0; k < 3; ++k) {
      if (e[k] < 0.02 * largest)
        r->warnings.push_back(dataset + "/" + cat + ": NOCS " + "xyz"[k] + " spans only " +
                              FormatNumber(e[k]) + ", under 2 % of the largest axis (" +
                              FormatNumber(largest) + "): a collapsed canonical space (" +
                              info.nocs_shape + " NOCS)");
    }
  }
  for (const auto& [inst, inside] : info.volume_inside) {
    if (inside == 0)
      r->warnings.push_back(dataset + "/" + cat + "/instances/" + inst + "/" + kVolumeField +
                            ": empty (no voxel above 0.5): the canonical shape encloses no volume");
  }
}

// The category's instance volumes and summaries.
void CheckCategoryArrays(const ZarrStore& ds, const std::string& dataset, const std::string& cat,
                         const std::set<std::string>& instances, const ExportOptions& o,
                         DatasetReport* r) {
  for (const std::string& inst : instances) {
    const std::string v =
        cat + "/instances/" + inst + "/" + kVolumeField + "/" + std::to_string(o.volume_size);
    StatusOr<ZarrArraySpec> s = ds.ReadArraySpec(v);
    if (!s.ok() || s->shape != std::vector<int64_t>(3, o.volume_size)) {
      r->problems.push_back(dataset + "/" + v + ": missing or not " +
                            std::to_string(o.volume_size) + "^3");
      continue;
    }
    const double inside = VolumeInside(ds, v, *s);
    if (inside < 0)
      r->problems.push_back(dataset + "/" + v + ": unreadable (expected one <f2 chunk)");
    else
      r->categories[cat].volume_inside[inst] = inside;
  }
  for (const char* sname : {kCanonicalBoxUnion, kTaskBoxUnion}) {
    StatusOr<ZarrArraySpec> s = ds.ReadArraySpec(cat + "/" + sname);
    if (!s.ok() || s->shape != std::vector<int64_t>{2, 3})
      r->problems.push_back(dataset + "/" + cat + "/" + sname + ": missing or not (2, 3)");
  }
}

// One category: its keys in order (contiguous, time-ordered videos), every sample's point count
// and, with `check`, its attributes, arrays and values, then the category's own arrays.
void InspectCategory(const ZarrStore& ds, const std::string& dataset, const std::string& cat,
                     bool check, const ExportOptions& o, DatasetReport* r) {
  CategoryInfo& info = r->categories[cat];
  StatusOr<nlohmann::json> cat_attrs = ds.ReadAttributes(cat);
  if (cat_attrs.ok() && cat_attrs->is_object() && cat_attrs->contains("nocs_shape")) {
    const nlohmann::json& shape = (*cat_attrs)["nocs_shape"];
    if (shape == "worn" || shape == "flat")
      info.nocs_shape = shape.get<std::string>();
    else
      r->problems.push_back(dataset + "/" + cat +
                            "/.zattrs: field 'nocs_shape': expected "
                            "\"worn\" or \"flat\"");
  }
  const std::vector<std::string> keys = SampleKeys(dataset, cat);
  info.frames = static_cast<int64_t>(keys.size());
  std::set<std::string> videos, instances, closed_videos;
  std::string last_video;
  int64_t last_frame = -1, total_points = 0;
  info.min_points = INT64_MAX;
  const SampleProblem problem = [&](const std::string& where, const std::string& what) {
    if (r->problems.size() < 200)
      r->problems.push_back(dataset + "/" + cat + "/samples/" + where + ": " + what);
  };
  for (const std::string& key : keys) {
    const std::optional<SampleKey> k = ParseSampleKey(key, cat);
    if (!k) {
      problem(key, "key is not <instance 5 digits>_" + cat + "_<video 6 digits>_<frame 6 digits>");
      continue;
    }
    const bool new_instance = instances.insert(k->instance).second;
    if (k->video != last_video) {
      if (!last_video.empty()) closed_videos.insert(last_video);
      if (closed_videos.count(k->video))
        problem(key, "video " + k->video + " is not contiguous in key order");
      last_video = k->video;
      last_frame = -1;
    }
    if (k->frame <= last_frame) problem(key, "frames of a video are not in time order");
    last_frame = k->frame;
    videos.insert(k->video);
    const std::string sg = cat + "/samples/" + key;
    StatusOr<ZarrArraySpec> pts = ds.ReadArraySpec(sg + "/" + SampleArrayName(SampleArray::kPoint));
    if (!pts.ok()) {
      problem(key, "point_cloud/point: " + pts.status().message());
      continue;
    }
    total_points += pts->shape[0];
    info.min_points = std::min(info.min_points, pts->shape[0]);
    info.max_points = std::max(info.max_points, pts->shape[0]);
    if (!check) continue;
    StatusOr<nlohmann::json> attrs = ds.ReadAttributes(sg);
    if (!attrs.ok() || !attrs->is_object()) {
      problem(key, ".zattrs missing");
      continue;
    }
    CheckSampleAttributes(*attrs, key, *k, problem);
    if (!CheckSampleArrays(ds, sg, key, problem)) continue;
    CheckSampleValues(ds, sg, key, *pts, o, problem);
    if (new_instance) info.nocs_extent.Extend(MeshNocsBox(ds, sg));
    const int64_t intersecting = CountMeshIntersections(ds, sg);
    if (intersecting < 0) {
      problem(key, "mesh: unreadable or faces out of range");
    } else {
      info.video_intersections[k->video].Add(intersecting);
    }
  }
  info.videos = static_cast<int64_t>(videos.size());
  info.instances = static_cast<int64_t>(instances.size());
  info.mean_points = info.frames > 0 ? static_cast<double>(total_points) / info.frames : 0;
  if (info.frames == 0) info.min_points = 0;
  if (check) {
    CheckCategoryArrays(ds, dataset, cat, instances, o, r);
    WarnDegenerateNocs(dataset, cat, info, r);
  }
}

}  // namespace

StatusOr<DatasetReport> InspectDataset(const std::string& dataset, bool check,
                                       const ExportOptions& o) {
  VRG_ASSIGN_OR_RETURN(const std::vector<std::string> cats, DatasetCategories(dataset));
  if (cats.empty())
    return Status::InvalidArgument(dataset +
                                   ": no <Category>/samples groups: not a VR-Folding dataset");
  VRG_ASSIGN_OR_RETURN(const ZarrStore ds, ZarrStore::Open(dataset, false));
  DatasetReport r;
  for (const std::string& cat : cats) InspectCategory(ds, dataset, cat, check, o, &r);
  return r;
}

nlohmann::json DatasetReportJson(const DatasetReport& r) {
  nlohmann::json cats = nlohmann::json::object();
  for (const auto& [name, c] : r.categories) {
    cats[name] = {{"frames", c.frames},         {"videos", c.videos},
                  {"instances", c.instances},   {"min_points", c.min_points},
                  {"max_points", c.max_points}, {"mean_points", c.mean_points}};
    cats[name]["nocs_shape"] = c.nocs_shape;
    if (!c.nocs_extent.Empty()) {
      const Vec3d e = c.nocs_extent.Size();
      cats[name]["nocs_extent"] = {e.x, e.y, e.z};
    }
    if (!c.volume_inside.empty()) cats[name]["volume_inside"] = c.volume_inside;
    if (!c.video_intersections.empty()) {
      nlohmann::json per_video = nlohmann::json::object();
      for (const auto& [video, t] : c.video_intersections) per_video[video] = t.ToJson();
      cats[name]["self_intersection"] = per_video;
    }
  }
  return {{"categories", cats}, {"ok", r.ok()}, {"problems", r.problems}, {"warnings", r.warnings}};
}

}  // namespace vrg
