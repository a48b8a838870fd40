#include "validation/tracking_eval.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <vector>

#include "core/file_util.h"
#include "core/options.h"
#include "core/random.h"
#include "core/time.h"
#include "dataset/splits.h"
#include "dataset/vrfolding_export.h"
#include "dataset/vrfolding_layout.h"
#include "validation/point_grid.h"
#include "validation/predictions.h"
#include "validation/samples.h"
#include "zarr/zarr_store.h"

namespace vrg {
namespace {

// One category's evaluation as it accumulates over the videos.
struct CategoryRun {
  std::string category;
  double max_edge = 1;  // the category's canonical box's longest edge (m): D_nocs' scale
  std::vector<double> d_nocs, d_chamf, d_corr;
  int64_t track_ns = 0, tracked = 0;
  double point_mesh_sum = 0, nocs_err_sum = 0;
  int64_t integrity_points = 0;
  // Per task: the frames' scores (indices into d_nocs, d_chamf, d_corr) and the videos.
  std::map<std::string, std::vector<size_t>> task_frames;
  std::map<std::string, int64_t> task_videos;
  std::unique_ptr<PredictionWriter> predictions;  // null: none written
  CategoryMetrics metrics;
};

StatusOr<nlohmann::json> ReadSplitsFile(const std::string& path) {
  if (path.empty()) return nlohmann::json(nullptr);
  VRG_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  nlohmann::json splits = nlohmann::json::parse(text, nullptr, false);
  if (splits.is_discarded() || !splits.contains("categories"))
    return Status::InvalidArgument(path + ": not a splits.json (no 'categories')");
  return splits;
}

// The category's instances in the split: all, the splits file's, or GarmentTracking's.
StatusOr<std::set<std::string>> SplitInstances(const std::string& dataset, const std::string& cat,
                                               const ValidateOptions& o,
                                               const nlohmann::json& splits_file) {
  VRG_ASSIGN_OR_RETURN(const std::vector<std::string> ids, DatasetInstanceIds(dataset, cat));
  std::set<std::string> chosen;
  if (o.split == "all") {
    chosen.insert(ids.begin(), ids.end());
    return chosen;
  }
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
  return chosen;
}

// The chosen instances' sample keys grouped by video id, each video's in order.
std::map<std::string, std::vector<std::string>> VideoKeys(const std::string& dataset,
                                                          const std::string& cat,
                                                          const std::set<std::string>& chosen) {
  std::vector<std::string> keys;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dataset + "/" + cat + "/samples", ec)) {
    const std::string k = e.path().filename().string();
    if (k[0] != '.' && chosen.count(k.substr(0, k.find('_')))) keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  std::map<std::string, std::vector<std::string>> videos;
  for (const std::string& k : keys) {
    const size_t b = k.rfind('_'), m = k.rfind('_', b - 1);
    videos[k.substr(m + 1, b - m - 1)].push_back(k);
  }
  return videos;
}

// The video's task from its episode id in the dataset's attributes; none when they lack the video.
std::optional<std::string> VideoTask(const nlohmann::json& root_attrs, const std::string& cat,
                                     const std::string& video) {
  // Attributes come from a file: every level is checked for its type before it is read.
  const nlohmann::json* j = &root_attrs;
  for (const std::string& key : {std::string("videos"), cat, video}) {
    if (!j->is_object() || !j->contains(key)) return std::nullopt;
    j = &(*j)[key];
  }
  if (!j->is_object() || !j->contains("episode_id") || !(*j)["episode_id"].is_string())
    return std::nullopt;
  const std::string ep = (*j)["episode_id"].get<std::string>();
  return ep.substr(0, ep.find('_'));
}

int NoiseLevel(InitMode m) {
  return m == InitMode::kGt ? 0 : m == InitMode::kNoise1 ? 1 : m == InitMode::kNoise2 ? 2 : 3;
}

// A random scale per axis of 1 +- 0.2 * level about the NOCS centre.
void ScaleAboutCentre(int level, Rng* noise, std::vector<Vec3f>* nocs) {
  const double k = level;
  Vec3f s;
  for (float* c : {&s.x, &s.y, &s.z}) *c = static_cast<float>(1 + 0.2 * k * noise->Uniform(-1, 1));
  for (Vec3f& q : *nocs)
    q = {(q.x - 0.5f) * s.x + 0.5f, (q.y - 0.5f) * s.y + 0.5f, (q.z - 0.5f) * s.z + 0.5f};
}

// The first frame's NOCS as a noisy initialisation: scaled, offset and jittered by `level`.
void PerturbFirstNocs(int level, Rng* noise, std::vector<Vec3f>* first_nocs) {
  const double k = level;
  Vec3f s, off;
  for (float* c : {&s.x, &s.y, &s.z}) *c = static_cast<float>(1 + 0.2 * k * noise->Uniform(-1, 1));
  for (float* c : {&off.x, &off.y, &off.z}) *c = static_cast<float>(0.1 * k * noise->Uniform());
  for (Vec3f& y : *first_nocs) {
    y = {(y.x - 0.5f) * s.x + 0.5f + off.x + static_cast<float>(0.05 * k * noise->Normal()),
         (y.y - 0.5f) * s.y + 0.5f + off.y + static_cast<float>(0.05 * k * noise->Normal()),
         (y.z - 0.5f) * s.z + 0.5f + off.z + static_cast<float>(0.05 * k * noise->Normal())};
  }
}

// Data integrity on every 20th input point: its distance to the GT mesh and its NOCS against the
// mesh's NOCS at the closest point; grasped ids out of range.
void CheckIntegrity(const TrackFrame& f, const Sample& sn, CategoryRun* run) {
  CategoryMetrics& cm = run->metrics;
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
    run->point_mesh_sum += best;
    cm.point_mesh_mm_max = std::max(cm.point_mesh_mm_max, 1000 * best);
    run->nocs_err_sum += Norm(ToDouble(f.gt_nocs[pi]) - best_nocs);
    ++run->integrity_points;
  }
  for (int32_t id : sn.grip_ids) {
    cm.bad_grip_ids += id < 0 || id >= static_cast<int32_t>(sn.verts.size());
  }
}

// A video's samples, each one's grasp interval (-1: outside any) and the frames inside one.
struct VideoFrames {
  std::vector<Sample> frames;
  std::vector<int> intervals;
  std::vector<size_t> valid;
};

StatusOr<VideoFrames> LoadVideo(const ZarrStore& ds, const std::string& cat,
                                const std::vector<std::string>& vkeys) {
  VideoFrames v;
  for (const std::string& k : vkeys) {
    VRG_ASSIGN_OR_RETURN(Sample s, LoadSample(ds, cat + "/samples/" + k));
    v.frames.push_back(std::move(s));
  }
  std::vector<bool> grasp;
  for (const Sample& s : v.frames) grasp.push_back(s.grasping);
  v.intervals = GripIntervals(grasp);
  for (size_t t = 0; t < v.frames.size(); ++t) {
    if (v.intervals[t] >= 0) v.valid.push_back(t);
  }
  return v;
}

// A video's query set: 6000 surface samples of its first evaluated frame, their NOCS (scaled at
// noise levels) as the query points, and each query point's NOCS-nearest sample (the GT
// correspondence) with its NOCS.
struct VideoQuery {
  Barycentric samples;
  std::vector<Vec3f> query;
  std::vector<int32_t> nearest;
  std::vector<Vec3f> gt_nocs;
};

VideoQuery MakeQuery(const Sample& first, uint32_t seed, int level, Rng* noise) {
  VideoQuery q;
  q.samples = SampleSurface(first, seed, 6000);
  const std::vector<Vec3f> gn = Interp(q.samples, first.mesh_nocs, first.faces);
  q.query = gn;
  if (level > 0) ScaleAboutCentre(level, noise, &q.query);
  q.nearest.resize(q.query.size());
  const PointGrid g(gn, 0.02);
  for (size_t i = 0; i < q.query.size(); ++i) q.nearest[i] = g.Nearest(q.query[i]);
  q.gt_nocs.resize(q.query.size());
  for (size_t i = 0; i < q.query.size(); ++i) q.gt_nocs[i] = gn[q.nearest[i]];
  return q;
}

// One video: its frames inside grasp intervals tracked pair by pair, scored, checked and (with
// predictions) written.
Status TrackVideo(const ZarrStore& ds, const std::string& video,
                  const std::vector<std::string>& vkeys, const std::string& video_task,
                  const ValidateOptions& o, CategoryRun* run) {
  const std::string& cat = run->category;
  const int level = NoiseLevel(o.init);
  const uint32_t seed = static_cast<uint32_t>(std::stoul(video));
  VRG_ASSIGN_OR_RETURN(const VideoFrames v, LoadVideo(ds, cat, vkeys));
  const std::vector<Sample>& frames = v.frames;
  const std::vector<int>& intervals = v.intervals;
  const std::vector<size_t>& valid = v.valid;
  if (valid.empty()) return Status::Ok();
  ++run->metrics.videos;
  ++run->task_videos[video_task];
  // The same draws at every level, scaled by it (1x, 2x, 3x), so the levels are comparable.
  Rng noise = Rng(seed).Fork(0x6e6f697365ULL);  // "noise"
  const VideoQuery vq = MakeQuery(frames[valid[0]], seed, level, &noise);
  const Barycentric& bc = vq.samples;
  const std::vector<Vec3f>& query = vq.query;
  const std::vector<int32_t>& nn = vq.nearest;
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
  if (level > 0) PerturbFirstNocs(level, &noise, &first_nocs);
  std::unique_ptr<Tracker> tracker = MakeTracker(o.tracker);
  tracker->SetCanonicalMesh(frames[valid[0]].mesh_nocs, frames[valid[0]].faces);
  tracker->Init(first, first_nocs, query);
  std::vector<double> video_corr;
  std::vector<Vec3f> prev_nocs = first_nocs;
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
    run->track_ns += MonotonicNowNs() - t0;
    ++run->tracked;
    CheckIntegrity(f, frames[next], run);
    if (run->predictions) {
      // GarmentTracking's layout: the group named after frame t holds frame t+1.
      const size_t t = valid[i];
      PredictionFrame pf{vkeys[t],
                         video,
                         static_cast<int64_t>(t),
                         intervals[t],
                         interval_frame[intervals[t]]++,
                         &prev_nocs,
                         &query,
                         &vq.gt_nocs,
                         &f,
                         &p,
                         &frames[next]};
      VRG_RETURN_IF_ERROR(run->predictions->Write(pf));
    }
    prev_nocs = p.nocs;
    run->d_nocs.push_back(NocsDistance(p.nocs, f.gt_nocs, run->max_edge));
    run->d_chamf.push_back(ChamferDistance(p.surface, f.gt_surface));
    run->d_corr.push_back(CorrespondenceDistance(p.surface, f.gt_surface));
    video_corr.push_back(run->d_corr.back());
    run->task_frames[video_task].push_back(run->d_corr.size() - 1);
  }
  run->metrics.d_corr_per_video.push_back(video_corr);
  run->metrics.video_names.push_back("video " + video + " (" + video_task + ")");
  return Status::Ok();
}

// The category's means, accuracies and frame rate, overall and per task.
CategoryMetrics Summarise(CategoryRun* run) {
  CategoryMetrics& cm = run->metrics;
  cm.frames = static_cast<int64_t>(run->d_corr.size());
  cm.d_nocs = MeanOfFinite(run->d_nocs);
  cm.d_chamf_m = MeanOfFinite(run->d_chamf);
  cm.d_corr_m = MeanOfFinite(run->d_corr);
  cm.accuracy = Accuracies(run->d_corr);
  cm.fps = run->track_ns > 0 ? run->tracked / NsToSeconds(run->track_ns) : 0;
  for (const auto& [task, idx] : run->task_frames) {
    std::vector<double> tn, tc, tr;
    for (size_t i : idx)
      tn.push_back(run->d_nocs[i]), tc.push_back(run->d_chamf[i]), tr.push_back(run->d_corr[i]);
    TaskMetrics& tm = cm.by_task[task];
    tm.frames = static_cast<int64_t>(idx.size());
    tm.videos = run->task_videos[task];
    tm.d_nocs = MeanOfFinite(tn);
    tm.d_chamf_m = MeanOfFinite(tc);
    tm.d_corr_m = MeanOfFinite(tr);
    tm.accuracy = Accuracies(tr);
  }
  if (run->integrity_points > 0) {
    const double n = static_cast<double>(run->integrity_points);
    cm.point_mesh_mm_mean = 1000 * run->point_mesh_sum / n;
    cm.nocs_error_mean = run->nocs_err_sum / n;
  }
  return cm;
}

}  // namespace

Status ValidateOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOption(split == "train" || split == "val" || split == "test" || split == "all",
                  "ValidateOptions.split", "must be train, val, test or all"));
  return CheckOption(tracker == "oracle" || tracker == "knn" || tracker == "mesh",
                     "ValidateOptions.tracker", "must be mesh, knn or oracle");
}

StatusOr<ValidationReport> Validate(const std::string& dataset, const ValidateOptions& o,
                                    ProgressReporter* progress) {
  VRG_RETURN_IF_ERROR(o.Check());
  VRG_ASSIGN_OR_RETURN(const std::vector<std::string> cats, DatasetCategories(dataset));
  if (cats.empty())
    return Status::InvalidArgument(dataset + ": not a VR-Folding dataset (no <Category>/samples)");
  VRG_ASSIGN_OR_RETURN(const ZarrStore ds, ZarrStore::Open(dataset, false));
  VRG_ASSIGN_OR_RETURN(const nlohmann::json splits_file, ReadSplitsFile(o.splits_json));
  ValidationReport report;
  if (!o.model_cmd.empty()) {
    // An external model: run it once, then score what it wrote.
    report.task = "external";
    VRG_ASSIGN_OR_RETURN(report.categories,
                         RunAndScoreModel(dataset, o.split, o.model_cmd, o.predictions_out, cats));
    return report;
  }
  std::set<std::string> tasks;
  VRG_ASSIGN_OR_RETURN(const nlohmann::json root_attrs, ds.ReadAttributes(""));
  std::map<std::string, std::map<std::string, std::vector<std::string>>> videos_by_cat;
  int64_t total_videos = 0;
  for (const std::string& cat : cats) {
    VRG_ASSIGN_OR_RETURN(const std::set<std::string> chosen,
                         SplitInstances(dataset, cat, o, splits_file));
    videos_by_cat[cat] = VideoKeys(dataset, cat, chosen);
    total_videos += static_cast<int64_t>(videos_by_cat[cat].size());
  }
  if (progress) progress->SetTotal(total_videos);
  for (const std::string& cat : cats) {
    CategoryRun run;
    run.category = cat;
    VRG_ASSIGN_OR_RETURN(run.max_edge, CanonicalBoxUnionMaxEdge(ds, cat));
    if (!o.predictions_out.empty()) {
      VRG_ASSIGN_OR_RETURN(run.predictions, PredictionWriter::Create(o.predictions_out, dataset,
                                                                     cat, o.split, o.tracker));
    }
    for (const auto& [video, vkeys] : videos_by_cat[cat]) {
      const std::optional<std::string> task = VideoTask(root_attrs, cat, video);
      if (task) tasks.insert(*task);
      VRG_RETURN_IF_ERROR(TrackVideo(ds, video, vkeys, task.value_or("unknown"), o, &run));
      if (progress) progress->Advance();
    }
    report.categories[cat] = Summarise(&run);
  }
  report.task = tasks.size() == 1 ? *tasks.begin() : (tasks.empty() ? "unknown" : "mixed");
  return report;
}

}  // namespace vrg
