#include "validation/tracking_eval.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "core/file_util.h"
#include "core/options.h"
#include "core/random.h"
#include "core/time.h"
#include "dataset/numpy_random.h"
#include "dataset/splits.h"
#include "dataset/vrfolding_export.h"
#include "image/png.h"
#include "validation/mesh_tracker.h"
#include "validation/point_grid.h"
#include "zarr/zarr_store.h"

namespace vrg {
namespace {

class OracleTracker : public Tracker {
 public:
  void Init(const TrackFrame&, const std::vector<Vec3f>&, const std::vector<Vec3f>&) override {}
  TrackPrediction Track(const TrackFrame& next) override { return {next.gt_nocs, next.gt_surface}; }
};

class KnnTracker : public Tracker {
 public:
  void Init(const TrackFrame& first, const std::vector<Vec3f>& first_nocs,
            const std::vector<Vec3f>& query) override {
    prev_points_ = first.points;
    prev_nocs_ = first_nocs;
    query_ = query;
  }
  TrackPrediction Track(const TrackFrame& next) override {
    TrackPrediction p;
    // NOCS propagation: each new point takes its nearest previous point's NOCS.
    const PointGrid prev(prev_points_, 0.01);
    p.nocs.resize(next.points.size());
    for (size_t i = 0; i < next.points.size(); ++i)
      p.nocs[i] = prev_nocs_[prev.Nearest(next.points[i])];
    // The query points: mean task-space position of the 4 points nearest in NOCS.
    const PointGrid nocs(p.nocs, 0.02);
    p.surface.resize(query_.size());
    for (size_t q = 0; q < query_.size(); ++q) {
      int32_t nn[8];
      const int n = nocs.KNearest(query_[q], 4, nn);
      Vec3f s(0, 0, 0);
      for (int k = 0; k < n; ++k) s += next.points[nn[k]];
      p.surface[q] = n > 0 ? s / static_cast<float>(n) : Vec3f(NAN, NAN, NAN);
    }
    prev_points_ = next.points;
    prev_nocs_ = p.nocs;
    return p;
  }

 private:
  std::vector<Vec3f> prev_points_, prev_nocs_, query_;
};

template <typename T>
std::vector<T> AsVector(const std::string& bytes) {
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

StatusOr<std::string> Read(const ZarrStore& ds, const std::string& name, int64_t* rows) {
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec s, ds.ReadArraySpec(name));
  VRG_ASSIGN_OR_RETURN(std::string b,
                       ds.ReadChunk(name, s, std::vector<int64_t>(s.shape.size(), 0)));
  if (rows) *rows = s.shape[0];
  return b;
}

std::vector<Vec3f> Halves3(const std::string& b, int64_t rows) {
  std::vector<Vec3f> v(static_cast<size_t>(rows));
  for (int64_t i = 0; i < rows; ++i) {
    uint16_t h[3];
    std::memcpy(h, b.data() + 6 * i, 6);
    v[i] = {HalfToFloat(h[0]), HalfToFloat(h[1]), HalfToFloat(h[2])};
  }
  return v;
}

struct Sample {
  std::vector<Vec3f> points, nocs;  // garment (cls 0) points
  std::vector<std::array<uint8_t, 3>> rgb;
  std::vector<Vec3f> verts, mesh_nocs;
  std::vector<int32_t> faces;
  std::vector<int32_t> grip_ids;  // both hands, without the -1s
  bool grasping = false;
};

StatusOr<Sample> LoadSample(const ZarrStore& ds, const std::string& sg) {
  Sample s;
  int64_t n = 0, nv = 0, nf = 0, k = 0;
  VRG_ASSIGN_OR_RETURN(const std::string pb, Read(ds, sg + "/point_cloud/point", &n));
  VRG_ASSIGN_OR_RETURN(const std::string nb, Read(ds, sg + "/point_cloud/nocs", nullptr));
  VRG_ASSIGN_OR_RETURN(const std::string cb, Read(ds, sg + "/point_cloud/cls", nullptr));
  VRG_ASSIGN_OR_RETURN(const std::string rb, Read(ds, sg + "/point_cloud/rgb", nullptr));
  const std::vector<Vec3f> pts = Halves3(pb, n), nocs = Halves3(nb, n);
  for (int64_t i = 0; i < n; ++i) {
    if (static_cast<uint8_t>(cb[i]) != 0) continue;
    s.points.push_back(pts[i]);
    s.nocs.push_back(nocs[i]);
    s.rgb.push_back({static_cast<uint8_t>(rb[3 * i]), static_cast<uint8_t>(rb[3 * i + 1]),
                     static_cast<uint8_t>(rb[3 * i + 2])});
  }
  VRG_ASSIGN_OR_RETURN(const std::string vb, Read(ds, sg + "/mesh/cloth_verts", &nv));
  VRG_ASSIGN_OR_RETURN(const std::string mb, Read(ds, sg + "/mesh/cloth_nocs_verts", nullptr));
  VRG_ASSIGN_OR_RETURN(const std::string fb, Read(ds, sg + "/mesh/cloth_faces_tri", &nf));
  s.verts = AsVector<Vec3f>(vb);
  s.verts.resize(nv);
  s.mesh_nocs = AsVector<Vec3f>(mb);
  s.mesh_nocs.resize(nv);
  s.faces = AsVector<int32_t>(fb);
  s.faces.resize(3 * nf);
  for (const char* side : {"left", "right"}) {
    VRG_ASSIGN_OR_RETURN(const std::string gb,
                         Read(ds, sg + "/grip_vertex_id/" + side + "_grip_vertex_id", &k));
    std::vector<int32_t> ids = AsVector<int32_t>(gb);
    ids.resize(static_cast<size_t>(k));
    if (!ids.empty() && ids[0] != -1) {
      s.grasping = true;
      s.grip_ids.insert(s.grip_ids.end(), ids.begin(), ids.end());
    }
  }
  return s;
}

// 8000 garment points (numpy's RandomState(seed).permutation(n)[:8000]), one per 2.5 mm voxel
// (first in sampled order), 4000 of those (a fresh RandomState(seed)).
Status ProcessPoints(const Sample& s, uint32_t seed, TrackFrame* f, const std::string& where) {
  const int64_t n = static_cast<int64_t>(s.points.size());
  if (n < 8000)
    return Status::InvalidArgument(where + ": " + std::to_string(n) +
                                   " garment points, the loader needs 8000");
  const std::vector<int64_t> perm = NumpyLegacyRandomState(seed).Permutation(n);
  std::vector<int64_t> kept;
  std::unordered_set<uint64_t> seen;
  for (int64_t i = 0; i < 8000; ++i) {
    if (seen.insert(CellKeyOf(s.points[perm[i]], 0.0025)).second) kept.push_back(perm[i]);
  }
  if (kept.size() < 4000)
    return Status::InvalidArgument(where + ": " + std::to_string(kept.size()) +
                                   " voxels, the loader needs 4000");
  const std::vector<int64_t> pick =
      NumpyLegacyRandomState(seed).Permutation(static_cast<int64_t>(kept.size()));
  f->points.resize(4000);
  f->gt_nocs.resize(4000);
  f->rgb.resize(4000);
  for (int i = 0; i < 4000; ++i) {
    f->points[i] = s.points[kept[pick[i]]];
    f->gt_nocs[i] = s.nocs[kept[pick[i]]];
    f->rgb[i] = s.rgb[kept[pick[i]]];
  }
  return Status::Ok();
}

struct Barycentric {
  std::vector<int32_t> tri;
  std::vector<Vec3f> w;
};

// 6000 area-weighted samples on the NOCS mesh, seeded by the video id.
Barycentric SampleSurface(const Sample& s, uint64_t seed, int count) {
  const size_t nt = s.faces.size() / 3;
  std::vector<double> cdf(nt);
  double total = 0;
  for (size_t t = 0; t < nt; ++t) {
    const Vec3d a = ToDouble(s.mesh_nocs[s.faces[3 * t]]),
                b = ToDouble(s.mesh_nocs[s.faces[3 * t + 1]]),
                c = ToDouble(s.mesh_nocs[s.faces[3 * t + 2]]);
    total += Norm(Cross(b - a, c - a));
    cdf[t] = total;
  }
  Rng rng = Rng(seed).Fork(0x73757266ULL);  // "surf"
  Barycentric bc;
  for (int i = 0; i < count; ++i) {
    const double u = rng.Uniform() * total;
    const int32_t t = static_cast<int32_t>(
        std::min<size_t>(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), nt - 1));
    double r1 = std::sqrt(rng.Uniform()), r2 = rng.Uniform();
    bc.tri.push_back(t);
    bc.w.push_back({static_cast<float>(1 - r1), static_cast<float>(r1 * (1 - r2)),
                    static_cast<float>(r1 * r2)});
  }
  return bc;
}

std::vector<Vec3f> Interp(const Barycentric& b, const std::vector<Vec3f>& v,
                          const std::vector<int32_t>& faces) {
  std::vector<Vec3f> out(b.tri.size());
  for (size_t i = 0; i < b.tri.size(); ++i) {
    const int32_t t = b.tri[i];
    out[i] = v[faces[3 * t]] * b.w[i].x + v[faces[3 * t + 1]] * b.w[i].y +
             v[faces[3 * t + 2]] * b.w[i].z;
  }
  return out;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  int64_t n = 0;
  for (double x : v) {
    if (std::isfinite(x)) s += x, ++n;
  }
  return n > 0 ? s / n : NAN;
}

}  // namespace

std::unique_ptr<Tracker> MakeTracker(const std::string& name) {
  if (name == "oracle") return std::make_unique<OracleTracker>();
  if (name == "knn") return std::make_unique<KnnTracker>();
  if (name == "mesh") return MakeMeshTracker();
  return nullptr;
}

Status ValidateOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOption(split == "train" || split == "val" || split == "test" || split == "all",
                  "ValidateOptions.split", "must be train, val, test or all"));
  return CheckOption(tracker == "oracle" || tracker == "knn" || tracker == "mesh",
                     "ValidateOptions.tracker", "must be mesh, knn or oracle");
}

double NocsDistance(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt,
                    double max_edge_m) {
  double s = 0;
  for (size_t i = 0; i < pred.size(); ++i) s += Norm(ToDouble(pred[i]) - ToDouble(gt[i]));
  return pred.empty() ? NAN : max_edge_m * s / static_cast<double>(pred.size());
}

double CorrespondenceDistance(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt) {
  double s = 0;
  for (size_t i = 0; i < pred.size(); ++i) s += Norm(ToDouble(pred[i]) - ToDouble(gt[i]));
  return pred.empty() ? NAN : s / static_cast<double>(pred.size());
}

double ChamferDistance(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
  for (const auto* v : {&a, &b}) {
    for (const Vec3f& p : *v) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return NAN;
    }
  }
  if (a.empty() || b.empty()) return NAN;
  auto one_way = [](const std::vector<Vec3f>& from, const std::vector<Vec3f>& to) {
    const PointGrid grid(to, 0.01);
    double s = 0;
    for (const Vec3f& p : from) s += Norm(ToDouble(p) - ToDouble(to[grid.Nearest(p)]));
    return s / static_cast<double>(from.size());
  };
  return 0.5 * (one_way(a, b) + one_way(b, a));
}

std::array<double, 5> Accuracies(const std::vector<double>& d) {
  std::array<double, 5> a{};
  if (d.empty()) return a;
  for (size_t k = 0; k < 5; ++k) {
    int64_t ok = 0;
    for (double x : d) ok += std::isfinite(x) && x <= kAccuracyThresholdsM[k];  // NaN fails
    a[k] = static_cast<double>(ok) / static_cast<double>(d.size());
  }
  return a;
}

std::vector<int> GripIntervals(const std::vector<bool>& g) {
  std::vector<int> id(g.size(), -1);
  int next = 0;
  size_t t = 0;
  while (t < g.size()) {
    if (!g[t]) {
      ++t;
      continue;
    }
    // Open at the first grasping frame; include frames up to and including the first frame with
    // both hands free (or the video's last frame).
    const int cur = next++;
    while (t < g.size()) {
      id[t] = cur;
      if (!g[t]) {
        ++t;
        break;
      }
      ++t;
    }
  }
  return id;
}

StatusOr<ValidationReport> Validate(const std::string& dataset, const ValidateOptions& o) {
  VRG_RETURN_IF_ERROR(o.Check());
  VRG_ASSIGN_OR_RETURN(const std::vector<std::string> cats, DatasetCategories(dataset));
  if (cats.empty())
    return Status::InvalidArgument(dataset + ": not a VR-Folding dataset (no <Category>/samples)");
  VRG_ASSIGN_OR_RETURN(const ZarrStore ds, ZarrStore::Open(dataset, false));
  nlohmann::json splits_file = nullptr;
  if (!o.splits_json.empty()) {
    VRG_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(o.splits_json));
    splits_file = nlohmann::json::parse(text, nullptr, false);
    if (splits_file.is_discarded() || !splits_file.contains("categories"))
      return Status::InvalidArgument(o.splits_json + ": not a splits.json (no 'categories')");
  }
  if (!o.model_cmd.empty()) {
    // An external model: run it once, then score what it wrote. Without --predictions-out its
    // predictions go to a fresh temporary folder, removed however scoring ends.
    std::string dir = o.predictions_out;
    struct RemoveOnExit {
      std::string path;
      ~RemoveOnExit() {
        std::error_code ec;
        if (!path.empty()) std::filesystem::remove_all(path, ec);
      }
    } temp;
    if (dir.empty()) {
      std::string pattern =
          std::filesystem::temp_directory_path().string() + "/vrg_predictions_XXXXXX";
      if (!mkdtemp(pattern.data()))
        return Status::IoError(pattern + ": cannot create a temporary folder for --model-cmd: " +
                               std::strerror(errno));
      dir = temp.path = pattern;
    }
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    auto quote = [](const std::string& v) {
      std::string q = "'";
      for (char c : v) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
      return q + "'";
    };
    // Exported, so that the command itself can use $VRG_... in its words.
    const std::string cmd = "export VRG_DATASET=" + quote(dataset) +
                            " VRG_SPLIT=" + quote(o.split) + " VRG_PREDICTION_DIR=" + quote(dir) +
                            "; " + o.model_cmd;
    const int rc = std::system(cmd.c_str());
    if (rc != 0)
      return Status::Internal("--model-cmd exited with status " + std::to_string(rc) + ": " +
                              o.model_cmd);
    ValidationReport report;
    report.task = "external";
    for (const std::string& cat : cats) {
      const std::string pred = dir + "/" + cat + "/prediction.zarr";
      if (!std::filesystem::exists(pred)) continue;
      VRG_ASSIGN_OR_RETURN(report.categories[cat], ScorePredictions(pred, dataset, cat));
    }
    if (report.categories.empty())
      return Status::InvalidArgument("--model-cmd wrote no " + dir + "/<Category>/prediction.zarr");
    return report;
  }
  ValidationReport report;
  std::set<std::string> tasks;
  VRG_ASSIGN_OR_RETURN(const nlohmann::json root_attrs, ds.ReadAttributes(""));
  const int level = o.init == InitMode::kGt       ? 0
                    : o.init == InitMode::kNoise1 ? 1
                    : o.init == InitMode::kNoise2 ? 2
                                                  : 3;
  for (const std::string& cat : cats) {
    // The instances of the split.
    VRG_ASSIGN_OR_RETURN(const std::vector<std::string> ids, DatasetInstanceIds(dataset, cat));
    std::set<std::string> chosen;
    if (o.split == "all") {
      chosen.insert(ids.begin(), ids.end());
    } else {
      nlohmann::json part;
      if (!splits_file.is_null()) {
        if (!splits_file["categories"].contains(cat))
          return Status::InvalidArgument(o.splits_json + ": no split for " + cat);
        part = splits_file["categories"][cat][o.split];
      } else {
        VRG_ASSIGN_OR_RETURN(const Splits s, GarmentTrackingSplit(ids, {8, 1, 1}, 0));
        part = SplitsJson(s)[o.split];
      }
      for (const auto& id : part) chosen.insert(id.get<std::string>());
    }
    // Keys grouped by video, in order.
    std::vector<std::string> keys;
    std::error_code ec;
    for (const auto& e :
         std::filesystem::directory_iterator(dataset + "/" + cat + "/samples", ec)) {
      const std::string k = e.path().filename().string();
      if (k[0] != '.' && chosen.count(k.substr(0, k.find('_')))) keys.push_back(k);
    }
    std::sort(keys.begin(), keys.end());
    std::map<std::string, std::vector<std::string>> videos;
    for (const std::string& k : keys) {
      const size_t b = k.rfind('_'), m = k.rfind('_', b - 1);
      videos[k.substr(m + 1, b - m - 1)].push_back(k);
    }
    CategoryMetrics& cm = report.categories[cat];
    double max_edge = 1;
    {
      int64_t rows = 0;
      VRG_ASSIGN_OR_RETURN(const std::string bb,
                           Read(ds, cat + "/summary/cloth_canonical_aabb_union", &rows));
      const std::vector<float> box = AsVector<float>(bb);
      max_edge = std::max({box[3] - box[0], box[4] - box[1], box[5] - box[2]});
    }
    std::vector<double> d_nocs, d_chamf, d_corr;
    int64_t track_ns = 0, tracked = 0;
    std::unique_ptr<ZarrStore> pred;
    if (!o.predictions_out.empty()) {
      const std::string pdir = o.predictions_out + "/" + cat;
      std::error_code rm_ec;
      std::filesystem::remove_all(pdir + "/prediction.zarr", rm_ec);
      VRG_ASSIGN_OR_RETURN(ZarrStore store, ZarrStore::Open(pdir + "/prediction.zarr"));
      pred = std::make_unique<ZarrStore>(store);
      VRG_RETURN_IF_ERROR(pred->WriteAttributes("", {{"subset", o.split}, {"tracker", o.tracker}}));
      VRG_RETURN_IF_ERROR(pred->CreateGroup("samples", nullptr));
      const std::string abs = std::filesystem::absolute(dataset + "/" + cat).string();
      VRG_RETURN_IF_ERROR(WriteFileAtomic(pdir + "/config.yaml",
                                          "config:\n  datamodule:\n    zarr_path: " + abs + "\n"));
    }
    int64_t batch_idx = 0;
    double point_mesh_sum = 0, nocs_err_sum = 0;
    int64_t integrity_points = 0;
    // Per task: the frames' scores (indices into d_nocs, d_chamf, d_corr) and the videos.
    std::map<std::string, std::vector<size_t>> task_frames;
    std::map<std::string, int64_t> task_videos;
    for (const auto& [video, vkeys] : videos) {
      std::string video_task = "unknown";
      if (root_attrs.contains("videos") && root_attrs["videos"].contains(cat) &&
          root_attrs["videos"][cat].contains(video)) {
        const std::string ep = root_attrs["videos"][cat][video].value("episode_id", "");
        video_task = ep.substr(0, ep.find('_'));
        tasks.insert(video_task);
      }
      const uint32_t seed = static_cast<uint32_t>(std::stoul(video));
      std::vector<Sample> frames;
      for (const std::string& k : vkeys) {
        VRG_ASSIGN_OR_RETURN(Sample s, LoadSample(ds, cat + "/samples/" + k));
        frames.push_back(std::move(s));
      }
      std::vector<bool> grasp;
      for (const Sample& s : frames) grasp.push_back(s.grasping);
      const std::vector<int> intervals = GripIntervals(grasp);
      std::vector<size_t> valid;
      for (size_t t = 0; t < frames.size(); ++t) {
        if (intervals[t] >= 0) valid.push_back(t);
      }
      if (valid.empty()) continue;
      ++cm.videos;
      ++task_videos[video_task];
      // Surface samples (constant per video) and the query set.
      const Barycentric bc = SampleSurface(frames[valid[0]], seed, 6000);
      const std::vector<Vec3f> gn = Interp(bc, frames[valid[0]].mesh_nocs, frames[valid[0]].faces);
      std::vector<Vec3f> query = gn;
      // The same draws at every level, scaled by it (1x, 2x, 3x), so the levels are comparable.
      Rng noise = Rng(seed).Fork(0x6e6f697365ULL);  // "noise"
      if (level > 0) {
        const double k = level;
        Vec3f s_mesh;
        for (float* c : {&s_mesh.x, &s_mesh.y, &s_mesh.z})
          *c = static_cast<float>(1 + 0.2 * k * noise.Uniform(-1, 1));
        for (Vec3f& q : query)
          q = {(q.x - 0.5f) * s_mesh.x + 0.5f, (q.y - 0.5f) * s_mesh.y + 0.5f,
               (q.z - 0.5f) * s_mesh.z + 0.5f};
      }
      // GT correspondence: each query point's NOCS-nearest surface sample.
      std::vector<int32_t> nn(query.size());
      {
        const PointGrid g(gn, 0.02);
        for (size_t i = 0; i < query.size(); ++i) nn[i] = g.Nearest(query[i]);
      }
      auto frame_input = [&](size_t t, TrackFrame* f) -> Status {
        VRG_RETURN_IF_ERROR(ProcessPoints(frames[t], seed, f, cat + "/samples/" + vkeys[t]));
        const std::vector<Vec3f> gs = Interp(bc, frames[t].verts, frames[t].faces);
        f->gt_surface.resize(query.size());
        for (size_t i = 0; i < query.size(); ++i) f->gt_surface[i] = gs[nn[i]];
        return Status::Ok();
      };
      TrackFrame first;
      VRG_RETURN_IF_ERROR(frame_input(valid[0], &first));
      std::vector<Vec3f> first_nocs = first.gt_nocs;
      if (level > 0) {
        const double k = level;
        Vec3f s, off;
        for (float* c : {&s.x, &s.y, &s.z})
          *c = static_cast<float>(1 + 0.2 * k * noise.Uniform(-1, 1));
        for (float* c : {&off.x, &off.y, &off.z})
          *c = static_cast<float>(0.1 * k * noise.Uniform());
        for (Vec3f& y : first_nocs) {
          y = {(y.x - 0.5f) * s.x + 0.5f + off.x + static_cast<float>(0.05 * k * noise.Normal()),
               (y.y - 0.5f) * s.y + 0.5f + off.y + static_cast<float>(0.05 * k * noise.Normal()),
               (y.z - 0.5f) * s.z + 0.5f + off.z + static_cast<float>(0.05 * k * noise.Normal())};
        }
      }
      std::unique_ptr<Tracker> tracker = MakeTracker(o.tracker);
      tracker->SetCanonicalMesh(frames[valid[0]].mesh_nocs, frames[valid[0]].faces);
      tracker->Init(first, first_nocs, query);
      std::vector<double> video_corr;
      std::vector<Vec3f> prev_nocs = first_nocs;
      std::vector<Vec3f> gt_nocs_points(query.size());
      for (size_t i = 0; i < query.size(); ++i) gt_nocs_points[i] = gn[nn[i]];
      std::map<int, int> interval_frame;  // frames seen per interval
      for (size_t i = 0; i < valid.size(); ++i) {
        const size_t next = valid[std::min(i + 1, valid.size() - 1)];  // the last frame twice
        TrackFrame f;
        VRG_RETURN_IF_ERROR(frame_input(next, &f));
        TrackFrame input = f;
        if (o.tracker != "oracle") {
          input.gt_nocs.clear();
          input.gt_surface.clear();
        }
        const int64_t t0 = MonotonicNowNs();
        const TrackPrediction p = tracker->Track(input);
        track_ns += MonotonicNowNs() - t0;
        ++tracked;
        // Data integrity: input points on the GT mesh, with the mesh's NOCS there; grip ids.
        const Sample& sn = frames[next];
        for (size_t pi = 0; pi < f.points.size(); pi += 20) {
          const Vec3d q = ToDouble(f.points[pi]);
          double best = INFINITY;
          Vec3d best_nocs;
          for (size_t t = 0; t + 2 < sn.faces.size(); t += 3) {
            const int32_t a = sn.faces[t], b = sn.faces[t + 1], c = sn.faces[t + 2];
            Vec3d w;
            const double d =
                Norm(q - ClosestPointOnTriangle(q, ToDouble(sn.verts[a]), ToDouble(sn.verts[b]),
                                                ToDouble(sn.verts[c]), &w));
            if (d < best) {
              best = d;
              best_nocs = ToDouble(sn.mesh_nocs[a]) * w.x + ToDouble(sn.mesh_nocs[b]) * w.y +
                          ToDouble(sn.mesh_nocs[c]) * w.z;
            }
          }
          point_mesh_sum += best;
          cm.point_mesh_mm_max = std::max(cm.point_mesh_mm_max, 1000 * best);
          nocs_err_sum += Norm(ToDouble(f.gt_nocs[pi]) - best_nocs);
          ++integrity_points;
        }
        for (int32_t id : sn.grip_ids) {
          cm.bad_grip_ids += id < 0 || id >= static_cast<int32_t>(sn.verts.size());
        }
        if (pred) {
          // GarmentTracking's layout: the group named after frame t holds frame t+1.
          const size_t t = valid[i];
          const std::string sg = "samples/" + vkeys[t];
          const int interval = intervals[t];
          VRG_RETURN_IF_ERROR(
              pred->CreateGroup(sg, {{"scale", 1.0},
                                     {"sample_id", vkeys[t]},
                                     {"garment_name", cat},
                                     {"batch_idx", batch_idx++},
                                     {"video_id", video},
                                     {"video_frame_idx", static_cast<int64_t>(t)},
                                     {"interval_id", interval},
                                     {"interval_frame_idx", interval_frame[interval]++}}));
          for (const char* g : {"point_cloud", "mesh_points", "gt_mesh"})
            VRG_RETURN_IF_ERROR(pred->CreateGroup(sg + "/" + g, nullptr));
          auto put3 = [&](const std::string& name, const std::vector<Vec3f>& v) {
            return pred->WriteArray(sg + "/" + name, {static_cast<int64_t>(v.size()), 3},
                                    ZarrDtype::kF4, v.data(), v.size() * 12);
          };
          VRG_RETURN_IF_ERROR(put3("point_cloud/input_prev_nocs", prev_nocs));
          VRG_RETURN_IF_ERROR(put3("point_cloud/pred_nocs", p.nocs));
          VRG_RETURN_IF_ERROR(put3("point_cloud/input_points", f.points));
          VRG_RETURN_IF_ERROR(put3("point_cloud/gt_nocs", f.gt_nocs));
          VRG_RETURN_IF_ERROR(pred->WriteArray(sg + "/point_cloud/input_rgb",
                                               {static_cast<int64_t>(f.rgb.size()), 3},
                                               ZarrDtype::kU1, f.rgb.data(), f.rgb.size() * 3));
          VRG_RETURN_IF_ERROR(put3("mesh_points/pred_nocs_points", query));
          VRG_RETURN_IF_ERROR(put3("mesh_points/pred_sim_points", p.surface));
          VRG_RETURN_IF_ERROR(put3("mesh_points/gt_sim_points", f.gt_surface));
          VRG_RETURN_IF_ERROR(put3("mesh_points/gt_nocs_points", gt_nocs_points));
          VRG_RETURN_IF_ERROR(put3("gt_mesh/cloth_verts", sn.verts));
          VRG_RETURN_IF_ERROR(put3("gt_mesh/cloth_nocs_verts", sn.mesh_nocs));
          VRG_RETURN_IF_ERROR(pred->WriteArray(
              sg + "/gt_mesh/cloth_faces_tri", {static_cast<int64_t>(sn.faces.size() / 3), 3},
              ZarrDtype::kI4, sn.faces.data(), sn.faces.size() * 4));
        }
        prev_nocs = p.nocs;
        d_nocs.push_back(NocsDistance(p.nocs, f.gt_nocs, max_edge));
        d_chamf.push_back(ChamferDistance(p.surface, f.gt_surface));
        d_corr.push_back(CorrespondenceDistance(p.surface, f.gt_surface));
        video_corr.push_back(d_corr.back());
        task_frames[video_task].push_back(d_corr.size() - 1);
      }
      cm.d_corr_per_video.push_back(video_corr);
    }
    cm.frames = static_cast<int64_t>(d_corr.size());
    cm.d_nocs = Mean(d_nocs);
    cm.d_chamf_m = Mean(d_chamf);
    cm.d_corr_m = Mean(d_corr);
    cm.accuracy = Accuracies(d_corr);
    cm.fps = track_ns > 0 ? tracked / NsToSeconds(track_ns) : 0;
    for (const auto& [task, idx] : task_frames) {
      std::vector<double> tn, tc, tr;
      for (size_t i : idx)
        tn.push_back(d_nocs[i]), tc.push_back(d_chamf[i]), tr.push_back(d_corr[i]);
      TaskMetrics& tm = cm.by_task[task];
      tm.frames = static_cast<int64_t>(idx.size());
      tm.videos = task_videos[task];
      tm.d_nocs = Mean(tn);
      tm.d_chamf_m = Mean(tc);
      tm.d_corr_m = Mean(tr);
      tm.accuracy = Accuracies(tr);
    }
    if (integrity_points > 0) {
      cm.point_mesh_mm_mean = 1000 * point_mesh_sum / static_cast<double>(integrity_points);
      cm.nocs_error_mean = nocs_err_sum / static_cast<double>(integrity_points);
    }
  }
  report.task = tasks.size() == 1 ? *tasks.begin() : (tasks.empty() ? "unknown" : "mixed");
  return report;
}

StatusOr<CategoryMetrics> ScorePredictions(const std::string& prediction_zarr,
                                           const std::string& dataset,
                                           const std::string& category) {
  VRG_ASSIGN_OR_RETURN(const ZarrStore ds, ZarrStore::Open(dataset, false));
  int64_t rows = 0;
  VRG_ASSIGN_OR_RETURN(const std::string bb,
                       Read(ds, category + "/summary/cloth_canonical_aabb_union", &rows));
  const std::vector<float> box = AsVector<float>(bb);
  const double max_edge = std::max({box[3] - box[0], box[4] - box[1], box[5] - box[2]});
  VRG_ASSIGN_OR_RETURN(const ZarrStore pz, ZarrStore::Open(prediction_zarr, false));
  std::vector<std::string> keys;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(prediction_zarr + "/samples", ec)) {
    const std::string k = e.path().filename().string();
    if (k[0] != '.') keys.push_back(k);
  }
  if (ec) return Status::NotFound(prediction_zarr + "/samples: cannot list: " + ec.message());
  std::sort(keys.begin(), keys.end());
  auto read3 = [&](const std::string& name) -> StatusOr<std::vector<Vec3f>> {
    int64_t n = 0;
    VRG_ASSIGN_OR_RETURN(const ZarrArraySpec s, pz.ReadArraySpec(name));
    if (s.dtype != ZarrDtype::kF4 || s.shape.size() != 2 || s.shape[1] != 3)
      return Status::DataLoss(prediction_zarr + "/" + name + ": expected <f4 (N, 3)");
    VRG_ASSIGN_OR_RETURN(const std::string b, Read(pz, name, &n));
    std::vector<Vec3f> v = AsVector<Vec3f>(b);
    v.resize(static_cast<size_t>(n));
    return v;
  };
  CategoryMetrics cm;
  std::vector<double> d_nocs, d_chamf, d_corr;
  std::set<std::string> videos;
  for (const std::string& k : keys) {
    const std::string sg = "samples/" + k;
    VRG_ASSIGN_OR_RETURN(const std::vector<Vec3f> pn, read3(sg + "/point_cloud/pred_nocs"));
    VRG_ASSIGN_OR_RETURN(const std::vector<Vec3f> gn, read3(sg + "/point_cloud/gt_nocs"));
    VRG_ASSIGN_OR_RETURN(const std::vector<Vec3f> ps, read3(sg + "/mesh_points/pred_sim_points"));
    VRG_ASSIGN_OR_RETURN(const std::vector<Vec3f> gs, read3(sg + "/mesh_points/gt_sim_points"));
    if (pn.size() != gn.size() || ps.size() != gs.size())
      return Status::DataLoss(prediction_zarr + "/" + sg + ": prediction and GT sizes differ");
    d_nocs.push_back(NocsDistance(pn, gn, max_edge));
    d_chamf.push_back(ChamferDistance(ps, gs));
    d_corr.push_back(CorrespondenceDistance(ps, gs));
    const size_t b = k.rfind('_'), m = k.rfind('_', b - 1);
    if (m != std::string::npos) videos.insert(k.substr(m + 1, b - m - 1));
  }
  cm.frames = static_cast<int64_t>(d_corr.size());
  cm.videos = static_cast<int64_t>(videos.size());
  cm.d_nocs = Mean(d_nocs);
  cm.d_chamf_m = Mean(d_chamf);
  cm.d_corr_m = Mean(d_corr);
  cm.accuracy = Accuracies(d_corr);
  return cm;
}

nlohmann::json ValidationReportJson(const ValidationReport& r, const ValidateOptions& o) {
  nlohmann::json cats = nlohmann::json::object();
  for (const auto& [name, c] : r.categories) {
    cats[name] = {
        {"task", r.task},
        {"frames", c.frames},
        {"videos", c.videos},
        {"A3cm", c.accuracy[0]},
        {"A5cm", c.accuracy[1]},
        {"A8cm", c.accuracy[2]},
        {"A10cm", c.accuracy[3]},
        {"A15cm", c.accuracy[4]},
        {"D_corr_cm", 100 * c.d_corr_m},
        {"D_chamf_cm", 100 * c.d_chamf_m},
        {"D_nocs", c.d_nocs},
        {"fps", c.fps},
        {"by_task",
         [&] {
           nlohmann::json t = nlohmann::json::object();
           for (const auto& [task, m] : c.by_task) {
             t[task] = {{"frames", m.frames},
                        {"videos", m.videos},
                        {"A3cm", m.accuracy[0]},
                        {"A5cm", m.accuracy[1]},
                        {"A8cm", m.accuracy[2]},
                        {"A10cm", m.accuracy[3]},
                        {"A15cm", m.accuracy[4]},
                        {"D_corr_cm", 100 * m.d_corr_m},
                        {"D_chamf_cm", 100 * m.d_chamf_m},
                        {"D_nocs", m.d_nocs}};
           }
           return t;
         }()},
        {"d_corr_cm_per_video",
         [&] {
           nlohmann::json v = nlohmann::json::array();
           for (const auto& d : c.d_corr_per_video) {
             nlohmann::json row = nlohmann::json::array();
             for (double x : d)
               row.push_back(std::isfinite(x) ? nlohmann::json(100 * x) : nlohmann::json(nullptr));
             v.push_back(row);
           }
           return v;
         }()},
        {"integrity",
         {{"point_mesh_mm_mean", c.point_mesh_mm_mean},
          {"point_mesh_mm_max", c.point_mesh_mm_max},
          {"nocs_error_mean", c.nocs_error_mean},
          {"bad_grip_ids", c.bad_grip_ids}}}};
  }
  return {{"split", o.split}, {"tracker", o.tracker}, {"task", r.task}, {"categories", cats}};
}

std::string ValidationReportMarkdown(const ValidationReport& r, const ValidateOptions& o) {
  std::string s =
      "# Validation: " + r.task + ", split " + o.split + ", tracker " + o.tracker + "\n\n";
  s += "| category | frames | A3cm | A5cm | A8cm | A10cm | A15cm | D_corr (cm) | D_chamf (cm) | "
       "D_nocs | tracker fps |\n";
  s += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  char buf[512];
  for (const auto& [name, c] : r.categories) {
    std::snprintf(buf, sizeof(buf),
                  "| %s | %lld | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %.4f | %.0f |\n",
                  name.c_str(), static_cast<long long>(c.frames), c.accuracy[0], c.accuracy[1],
                  c.accuracy[2], c.accuracy[3], c.accuracy[4], 100 * c.d_corr_m, 100 * c.d_chamf_m,
                  c.d_nocs, c.fps);
    s += buf;
  }
  // The paper's Table 1 layout, a row per task and category, when the dataset mixes tasks.
  std::set<std::string> task_names;
  for (const auto& [name, c] : r.categories)
    for (const auto& [task, m] : c.by_task) task_names.insert(task);
  if (task_names.size() > 1) {
    s += "\nPer task:\n\n| task | category | frames | A3cm | A5cm | A8cm | A10cm | A15cm | "
         "D_corr (cm) | D_chamf (cm) | D_nocs |\n";
    s += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const std::string& task : task_names) {
      for (const auto& [name, c] : r.categories) {
        const auto it = c.by_task.find(task);
        if (it == c.by_task.end()) continue;
        const TaskMetrics& m = it->second;
        std::snprintf(
            buf, sizeof(buf),
            "| %s | %s | %lld | %.3f | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %.4f |\n",
            task.c_str(), name.c_str(), static_cast<long long>(m.frames), m.accuracy[0],
            m.accuracy[1], m.accuracy[2], m.accuracy[3], m.accuracy[4], 100 * m.d_corr_m,
            100 * m.d_chamf_m, m.d_nocs);
        s += buf;
      }
    }
  }
  s += "\nData integrity (every 20th input point of every evaluated frame):\n\n";
  s += "| category | point to GT mesh, mean (mm) | max (mm) | NOCS vs mesh NOCS, mean | grasped "
       "ids out of range |\n";
  s += "| --- | --- | --- | --- | --- |\n";
  for (const auto& [name, c] : r.categories) {
    std::snprintf(buf, sizeof(buf), "| %s | %.2f | %.2f | %.4f | %lld |\n", name.c_str(),
                  c.point_mesh_mm_mean, c.point_mesh_mm_max, c.nocs_error_mean,
                  static_cast<long long>(c.bad_grip_ids));
    s += buf;
  }
  return s;
}

Status WriteDCorrPlot(const std::string& path, const ValidationReport& r) {
  const int W = 800, panel = 220, margin = 30;
  const int H = std::max<int>(1, static_cast<int>(r.categories.size())) * panel;
  std::vector<uint8_t> img(static_cast<size_t>(W) * H * 3, 255);
  auto put = [&](int x, int y, const uint8_t* c) {
    if (x < 0 || y < 0 || x >= W || y >= H) return;
    uint8_t* p = &img[3 * (static_cast<size_t>(y) * W + x)];
    p[0] = c[0], p[1] = c[1], p[2] = c[2];
  };
  auto line = [&](int x0, int y0, int x1, int y1, const uint8_t* c) {
    const int n = std::max(std::abs(x1 - x0), std::abs(y1 - y0)) + 1;
    for (int i = 0; i <= n; ++i) put(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n, c);
  };
  static const uint8_t kPalette[6][3] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},
                                         {214, 39, 40},  {148, 103, 189}, {140, 86, 75}};
  const uint8_t grey[3] = {170, 170, 170}, black[3] = {0, 0, 0};
  int row = 0;
  for (const auto& [name, c] : r.categories) {
    const int top = row * panel + 10, bottom = (row + 1) * panel - margin;
    double ymax = 0.30;  // m; at least 30 cm
    size_t xmax = 1;
    for (const auto& v : c.d_corr_per_video) {
      xmax = std::max(xmax, v.size());
      for (double d : v) {
        if (std::isfinite(d)) ymax = std::max(ymax, d);
      }
    }
    line(margin, top, margin, bottom, black);
    line(margin, bottom, W - 10, bottom, black);
    for (double cm : {0.03, 0.05, 0.10, 0.15}) {  // the A_d thresholds
      const int y = bottom - static_cast<int>((bottom - top) * cm / ymax);
      for (int x = margin; x < W - 10; x += 4) put(x, y, grey);
    }
    for (size_t vi = 0; vi < c.d_corr_per_video.size(); ++vi) {
      const auto& v = c.d_corr_per_video[vi];
      const uint8_t* col = kPalette[vi % 6];
      for (size_t i = 1; i < v.size(); ++i) {
        if (!std::isfinite(v[i - 1]) || !std::isfinite(v[i])) continue;
        auto px = [&](size_t k) {
          return margin + static_cast<int>((W - 10 - margin) * k / std::max<size_t>(1, xmax - 1));
        };
        auto py = [&](double d) { return bottom - static_cast<int>((bottom - top) * d / ymax); };
        line(px(i - 1), py(v[i - 1]), px(i), py(v[i]), col);
      }
    }
    ++row;
  }
  return WritePngRgb(path, W, H, img);
}

}  // namespace vrg
