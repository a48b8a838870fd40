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
#include "core/options.h"
#include "core/random.h"
#include "core/time.h"
#include "dataset/winding_number.h"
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

template <typename T>
std::vector<T> AsVector(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

// Writes `data` as a one-chunk array.
template <typename T>
Status Put(const ZarrStore& s, const std::string& name, std::vector<int64_t> shape, ZarrDtype dt,
           const T* data, size_t count, nlohmann::json fill = 0) {
  return s.WriteArray(name, shape, dt, data, count * sizeof(T), fill);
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

}  // namespace

StatusOr<ExportReport> ExportVrFolding(const std::vector<std::string>& stores,
                                       const std::string& out, const ExportOptions& o,
                                       ProgressReporter* progress) {
  VRG_RETURN_IF_ERROR(o.Check());
  const int64_t wall_start = MonotonicNowNs();
  // Every complete render group of every store.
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
      if (!attrs.is_object() || attrs.value("schema", "") != "vrg.render/1") continue;
      if (!attrs.value("complete", false)) {
        return Status(
            StatusCode::kFailedPrecondition,
            store_path + "/" + g +
                ": the render is not complete; run `vrgarment render` again to finish it");
      }
      Episode ep;
      ep.store = store_path;
      ep.group = g;
      ep.episode_id = attrs.value("episode_id", g);
      ep.category = attrs.value("category", "");
      ep.garment_hash = attrs["settings"].value("recording_garment_hash", "");
      ep.attrs = attrs;
      episodes.push_back(ep);
    }
  }
  if (episodes.empty())
    return Status::InvalidArgument("export: no complete render groups in the given stores");
  std::sort(episodes.begin(), episodes.end(), [](const Episode& a, const Episode& b) {
    return a.category != b.category ? a.category < b.category : a.episode_id < b.episode_id;
  });
  // Ids per category.
  std::map<std::string, std::map<std::string, std::string>> instance_of;  // category -> hash -> id
  std::map<std::string, int64_t> videos;
  for (Episode& ep : episodes) {
    auto& inst = instance_of[ep.category];
    if (!inst.count(ep.garment_hash))
      inst[ep.garment_hash] = Pad(static_cast<int64_t>(inst.size()), 5);
    ep.instance_id = inst[ep.garment_hash];
    ep.video_id = Pad(videos[ep.category]++, 6);
  }

  const std::string tmp = out + ".tmp-" + std::to_string(getpid());
  std::error_code ec;
  fs::remove_all(tmp, ec);
  VRG_ASSIGN_OR_RETURN(const ZarrStore ds, ZarrStore::Open(tmp));
  ExportReport report;
  std::map<std::string, std::array<Vec3d, 2>> canon_box, task_box;  // category -> min, max
  std::set<std::pair<std::string, std::string>> volumes_done;
  nlohmann::json video_map = nlohmann::json::object(), instance_map = nlohmann::json::object();
  const BuildInfo& b = GetBuildInfo();

  for (const Episode& ep : episodes) {
    const std::string cat = ep.category;
    if (!report.videos_per_category.count(cat)) {
      VRG_RETURN_IF_ERROR(ds.CreateGroup(cat, nullptr));
      VRG_RETURN_IF_ERROR(ds.CreateGroup(cat + "/samples", nullptr));
      VRG_RETURN_IF_ERROR(ds.CreateGroup(cat + "/instances", nullptr));
      VRG_RETURN_IF_ERROR(ds.CreateGroup(cat + "/summary", nullptr));
      canon_box[cat] = {Vec3d(INFINITY, INFINITY, INFINITY),
                        Vec3d(-INFINITY, -INFINITY, -INFINITY)};
      task_box[cat] = canon_box[cat];
    }
    ++report.videos_per_category[cat];
    VRG_ASSIGN_OR_RETURN(const ZarrStore src, ZarrStore::Open(ep.store, false));
    const std::string g = ep.group + "/";
    auto spec = [&](RenderArray id) { return src.ReadArraySpec(g + RenderArrayName(id)); };
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec faces_spec, spec(RenderArray::kFaces));
    VRG_ASSIGN_OR_RETURN(
        const std::string faces_bytes,
        src.ReadChunk(g + RenderArrayName(RenderArray::kFaces), faces_spec, {0, 0}));
    const std::vector<int32_t> faces = AsVector<int32_t>(faces_bytes);
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec nocs_spec, spec(RenderArray::kMeshNocs));
    VRG_ASSIGN_OR_RETURN(
        const std::string nocs_bytes,
        src.ReadChunk(g + RenderArrayName(RenderArray::kMeshNocs), nocs_spec, {0, 0}));
    const std::vector<float> mesh_nocs = AsVector<float>(nocs_bytes);
    const int64_t N = nocs_spec.shape[0], T = faces_spec.shape[0];
    // The box the NOCS is normalised by (canonical frame, metres): D_nocs inverts it. Older
    // stores lack the attribute: then the cube with the same centre and scale, derived from the
    // rest mesh and its NOCS (nocs = (rest - centre) / max_edge + 0.5).
    {
      Vec3d mn, mx;
      if (ep.attrs.contains("canonical_box")) {
        const auto& cb = ep.attrs["canonical_box"];
        mn = {cb["min"][0], cb["min"][1], cb["min"][2]};
        mx = {cb["max"][0], cb["max"][1], cb["max"][2]};
      } else {
        VRG_ASSIGN_OR_RETURN(const ZarrArraySpec rest_spec, spec(RenderArray::kMeshRest));
        VRG_ASSIGN_OR_RETURN(
            const std::string rest_b,
            src.ReadChunk(g + RenderArrayName(RenderArray::kMeshRest), rest_spec, {0, 0}));
        const std::vector<float> rest = AsVector<float>(rest_b);
        int64_t far = 0;
        double best = 0;
        for (int64_t i = 1; i < N; ++i) {
          const double d = std::hypot(rest[3 * i] - rest[0], rest[3 * i + 1] - rest[1],
                                      rest[3 * i + 2] - rest[2]);
          if (d > best) best = d, far = i;
        }
        const double dn =
            std::hypot(mesh_nocs[3 * far] - mesh_nocs[0], mesh_nocs[3 * far + 1] - mesh_nocs[1],
                       mesh_nocs[3 * far + 2] - mesh_nocs[2]);
        const double edge = dn > 0 ? best / dn : 1;
        const Vec3d c(rest[0] - (mesh_nocs[0] - 0.5) * edge, rest[1] - (mesh_nocs[1] - 0.5) * edge,
                      rest[2] - (mesh_nocs[2] - 0.5) * edge);
        mn = c - Vec3d(edge, edge, edge) * 0.5;
        mx = c + Vec3d(edge, edge, edge) * 0.5;
      }
      auto& bx = canon_box[cat];
      bx[0] = {std::min(bx[0].x, mn.x), std::min(bx[0].y, mn.y), std::min(bx[0].z, mn.z)};
      bx[1] = {std::max(bx[1].x, mx.x), std::max(bx[1].y, mx.y), std::max(bx[1].z, mx.z)};
    }
    // The instance's winding-number volume, once.
    if (!volumes_done.count({cat, ep.instance_id})) {
      volumes_done.insert({cat, ep.instance_id});
      std::vector<Vec3d> v;
      for (int64_t i = 0; i < N; ++i)
        v.push_back({mesh_nocs[3 * i], mesh_nocs[3 * i + 1], mesh_nocs[3 * i + 2]});
      std::vector<std::array<int32_t, 3>> f;
      for (int64_t t = 0; t < T; ++t)
        f.push_back({faces[3 * t], faces[3 * t + 1], faces[3 * t + 2]});
      const WindingNumber wn(std::move(v), std::move(f));
      const std::vector<float> field = WindingNumberGrid(wn, o.volume_size);
      std::vector<uint16_t> half(field.size());
      FloatsToHalves(field.data(), field.size(), half.data());
      const std::string ig = cat + "/instances/" + ep.instance_id;
      VRG_RETURN_IF_ERROR(ds.CreateGroup(ig, nlohmann::json{{"garment_hash", ep.garment_hash}}));
      VRG_RETURN_IF_ERROR(ds.CreateGroup(ig + "/volume", nullptr));
      VRG_RETURN_IF_ERROR(ds.CreateGroup(ig + "/volume/nocs_winding_number_field", nullptr));
      const int64_t n = o.volume_size;
      VRG_RETURN_IF_ERROR(Put(ds, ig + "/volume/nocs_winding_number_field/" + std::to_string(n),
                              {n, n, n}, ZarrDtype::kF2, half.data(), half.size()));
      ++report.instances_per_category[cat];
      instance_map[cat][ep.instance_id] = {{"garment_hash", ep.garment_hash},
                                           {"first_episode", ep.episode_id}};
    }
    video_map[cat][ep.video_id] = {{"episode_id", ep.episode_id},
                                   {"instance_id", ep.instance_id},
                                   {"store", ep.store},
                                   {"recording", ep.attrs.value("recording", "")}};

    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec pts_spec, spec(RenderArray::kPoints));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec pn_spec, spec(RenderArray::kPointNocs));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec prgb_spec, spec(RenderArray::kPointRgb));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec pcls_spec, spec(RenderArray::kPointCls));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec pview_spec, spec(RenderArray::kPointView));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec pcount_spec, spec(RenderArray::kPointCount));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec verts_spec, spec(RenderArray::kVerts));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec grip_spec, spec(RenderArray::kGrip));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec hand_spec, spec(RenderArray::kHandPose));
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec fi_spec, spec(RenderArray::kFrameIndex));
    const int64_t F = pts_spec.shape[0], V = ep.attrs.value("views", 4);
    const uint64_t video_key = ep.attrs.value("video_key", uint64_t{0});
    for (int64_t k = 0; k < F; ++k) {
      auto chunk = [&](RenderArray id, const ZarrArraySpec& s) {
        std::vector<int64_t> idx(s.shape.size(), 0);
        idx[0] = k;
        return src.ReadChunk(g + RenderArrayName(id), s, idx);
      };
      VRG_ASSIGN_OR_RETURN(const std::string count_b, chunk(RenderArray::kPointCount, pcount_spec));
      const int32_t count = AsVector<int32_t>(count_b)[0];
      VRG_ASSIGN_OR_RETURN(const std::string pts_b, chunk(RenderArray::kPoints, pts_spec));
      VRG_ASSIGN_OR_RETURN(const std::string pn_b, chunk(RenderArray::kPointNocs, pn_spec));
      VRG_ASSIGN_OR_RETURN(const std::string prgb_b, chunk(RenderArray::kPointRgb, prgb_spec));
      VRG_ASSIGN_OR_RETURN(const std::string pcls_b, chunk(RenderArray::kPointCls, pcls_spec));
      VRG_ASSIGN_OR_RETURN(const std::string pview_b, chunk(RenderArray::kPointView, pview_spec));
      const std::vector<float> pts = AsVector<float>(pts_b);
      const std::vector<uint16_t> pn = AsVector<uint16_t>(pn_b);
      const std::vector<uint8_t> prgb = AsVector<uint8_t>(prgb_b), pcls = AsVector<uint8_t>(pcls_b),
                                 pview = AsVector<uint8_t>(pview_b);
      // Subsample to the requested count (deterministic), keeping view order.
      std::vector<int32_t> keep(count);
      for (int32_t i = 0; i < count; ++i) keep[i] = i;
      if (count > o.points) {
        Rng rng = Rng(o.seed ^ video_key).Fork(static_cast<uint64_t>(k));
        for (int32_t i = 0; i < o.points; ++i) {
          const int32_t j =
              i + static_cast<int32_t>(rng.UniformInt(static_cast<uint64_t>(count - i)));
          std::swap(keep[i], keep[j]);
        }
        keep.resize(o.points);
        std::sort(keep.begin(), keep.end());
      }
      const size_t n = keep.size();
      std::vector<uint16_t> point(3 * n), nocs(3 * n);
      std::vector<uint8_t> rgb(3 * n), cls(n);
      std::vector<int64_t> sizes(static_cast<size_t>(V), 0);
      std::vector<float> f32(3 * n);
      for (size_t i = 0; i < n; ++i) {
        const int32_t s = keep[i];
        for (int c = 0; c < 3; ++c) {
          f32[3 * i + c] = pts[3 * s + c];
          nocs[3 * i + c] = pn[3 * s + c];
          rgb[3 * i + c] = prgb[3 * s + c];
        }
        cls[i] = pcls[s];
        if (pview[s] < V) ++sizes[pview[s]];
      }
      FloatsToHalves(f32.data(), f32.size(), point.data());
      // The loader's constraints, on the stored (float16) garment points.
      const LoaderCounts counts = CountLoaderPoints(point.data(), cls.data(), n, o.voxel_m);
      const int64_t garment = counts.garment_points, voxel_count = counts.voxels;
      VRG_ASSIGN_OR_RETURN(const std::string fi_b, chunk(RenderArray::kFrameIndex, fi_spec));
      const int32_t source_frame = AsVector<int32_t>(fi_b)[0];
      if (garment < o.min_garment_points || voxel_count < o.min_voxels) {
        report.dropped.push_back(ep.episode_id + " frame " + std::to_string(source_frame) + ": " +
                                 std::to_string(garment) + " garment points in " +
                                 std::to_string(voxel_count) + " voxels (the loader needs " +
                                 std::to_string(o.min_garment_points) + " and " +
                                 std::to_string(o.min_voxels) + ")");
        if (progress) progress->Advance();
        continue;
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
      const int64_t ni = static_cast<int64_t>(n);
      VRG_RETURN_IF_ERROR(
          Put(ds, sg + "/point_cloud/point", {ni, 3}, ZarrDtype::kF2, point.data(), point.size()));
      VRG_RETURN_IF_ERROR(
          Put(ds, sg + "/point_cloud/nocs", {ni, 3}, ZarrDtype::kF2, nocs.data(), nocs.size()));
      VRG_RETURN_IF_ERROR(
          Put(ds, sg + "/point_cloud/rgb", {ni, 3}, ZarrDtype::kU1, rgb.data(), rgb.size()));
      VRG_RETURN_IF_ERROR(
          Put(ds, sg + "/point_cloud/cls", {ni}, ZarrDtype::kU1, cls.data(), cls.size()));
      VRG_RETURN_IF_ERROR(
          Put(ds, sg + "/point_cloud/sizes", {V}, ZarrDtype::kI8, sizes.data(), sizes.size()));
      VRG_ASSIGN_OR_RETURN(const std::string verts_b, chunk(RenderArray::kVerts, verts_spec));
      const std::vector<float> verts = AsVector<float>(verts_b);
      for (int64_t i = 0; i < N; ++i) {
        auto& bx = task_box[cat];
        const Vec3d p(verts[3 * i], verts[3 * i + 1], verts[3 * i + 2]);
        bx[0] = {std::min(bx[0].x, p.x), std::min(bx[0].y, p.y), std::min(bx[0].z, p.z)};
        bx[1] = {std::max(bx[1].x, p.x), std::max(bx[1].y, p.y), std::max(bx[1].z, p.z)};
      }
      VRG_RETURN_IF_ERROR(
          Put(ds, sg + "/mesh/cloth_verts", {N, 3}, ZarrDtype::kF4, verts.data(), verts.size()));
      VRG_RETURN_IF_ERROR(Put(ds, sg + "/mesh/cloth_nocs_verts", {N, 3}, ZarrDtype::kF4,
                              mesh_nocs.data(), mesh_nocs.size()));
      VRG_RETURN_IF_ERROR(Put(ds, sg + "/mesh/cloth_faces_tri", {T, 3}, ZarrDtype::kI4,
                              faces.data(), faces.size()));
      VRG_ASSIGN_OR_RETURN(const std::string grip_b, chunk(RenderArray::kGrip, grip_spec));
      const std::vector<int32_t> grip = AsVector<int32_t>(grip_b);
      for (int hnd = 0; hnd < 2; ++hnd) {
        std::vector<int32_t> ids;
        for (int j = 0; j < 8; ++j) {
          if (grip[hnd * 8 + j] >= 0) ids.push_back(grip[hnd * 8 + j]);
        }
        if (ids.empty()) ids.push_back(-1);
        VRG_RETURN_IF_ERROR(
            Put(ds, sg + "/grip_vertex_id/" + (hnd == 0 ? "left" : "right") + "_grip_vertex_id",
                {static_cast<int64_t>(ids.size())}, ZarrDtype::kI4, ids.data(), ids.size()));
      }
      VRG_ASSIGN_OR_RETURN(const std::string hand_b, chunk(RenderArray::kHandPose, hand_spec));
      const std::vector<float> hand = AsVector<float>(hand_b);
      for (int hnd = 0; hnd < 2; ++hnd) {
        std::vector<float> pos, rot;
        for (int j = 0; j < 26; ++j) {
          const float* q = &hand[(hnd * 26 + j) * 8];
          pos.insert(pos.end(), q, q + 3);
          rot.insert(rot.end(), q + 3, q + 7);
        }
        const std::string side = hnd == 0 ? "left" : "right";
        VRG_RETURN_IF_ERROR(Put(ds, sg + "/hand_pose/" + side + "_hand_pos", {26, 3},
                                ZarrDtype::kF4, pos.data(), pos.size()));
        VRG_RETURN_IF_ERROR(Put(ds, sg + "/hand_pose/" + side + "_hand_rot", {26, 4},
                                ZarrDtype::kF4, rot.data(), rot.size()));
      }
      ++report.frames_per_category[cat];
      ++report.frames;
      if (progress) progress->Advance();
    }
  }
  for (const auto& [cat, bx] : canon_box) {
    const float c[6] = {static_cast<float>(bx[0].x), static_cast<float>(bx[0].y),
                        static_cast<float>(bx[0].z), static_cast<float>(bx[1].x),
                        static_cast<float>(bx[1].y), static_cast<float>(bx[1].z)};
    VRG_RETURN_IF_ERROR(
        Put(ds, cat + "/summary/cloth_canonical_aabb_union", {2, 3}, ZarrDtype::kF4, c, 6));
    const auto& tb = task_box[cat];
    const float t[6] = {static_cast<float>(tb[0].x), static_cast<float>(tb[0].y),
                        static_cast<float>(tb[0].z), static_cast<float>(tb[1].x),
                        static_cast<float>(tb[1].y), static_cast<float>(tb[1].z)};
    VRG_RETURN_IF_ERROR(Put(ds, cat + "/summary/cloth_aabb_union", {2, 3}, ZarrDtype::kF4, t, 6));
  }
  VRG_RETURN_IF_ERROR(
      ds.WriteAttributes("", {{"schema", "vrg.vrfolding/1"},
                              {"software", {{"version", b.version}, {"git_hash", b.git_hash}}},
                              {"videos", video_map},
                              {"instances", instance_map},
                              {"points", o.points},
                              {"seed", o.seed},
                              {"dropped_frames", report.dropped}}));
  VRG_RETURN_IF_ERROR(Publish(tmp, out));
  report.wall_s = NsToSeconds(MonotonicNowNs() - wall_start);
  return report;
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

}  // namespace vrg
