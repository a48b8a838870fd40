#include "validation/predictions.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>

#include "core/file_util.h"
#include "dataset/vrfolding_layout.h"

namespace vrg {

StatusOr<std::unique_ptr<PredictionWriter>> PredictionWriter::Create(const std::string& dir,
                                                                     const std::string& dataset,
                                                                     const std::string& category,
                                                                     const std::string& split,
                                                                     const std::string& tracker) {
  const std::string pdir = dir + "/" + category;
  std::error_code rm_ec;
  std::filesystem::remove_all(pdir + "/prediction.zarr", rm_ec);
  VRG_ASSIGN_OR_RETURN(ZarrStore store, ZarrStore::Open(pdir + "/prediction.zarr"));
  std::unique_ptr<PredictionWriter> w(new PredictionWriter(store));
  w->category_ = category;
  VRG_RETURN_IF_ERROR(w->store_.WriteAttributes("", {{"subset", split}, {"tracker", tracker}}));
  VRG_RETURN_IF_ERROR(w->store_.CreateGroup("samples", nullptr));
  const std::string abs = std::filesystem::absolute(dataset + "/" + category).string();
  VRG_RETURN_IF_ERROR(WriteFileAtomic(pdir + "/config.yaml",
                                      "config:\n  datamodule:\n    zarr_path: " + abs + "\n"));
  return w;
}

Status PredictionWriter::Write(const PredictionFrame& f) {
  ZarrStore* pred = &store_;
  const std::string sg = "samples/" + f.key;
  VRG_RETURN_IF_ERROR(pred->CreateGroup(sg, {{"scale", 1.0},
                                             {"sample_id", f.key},
                                             {"garment_name", category_},
                                             {"batch_idx", batch_idx_++},
                                             {"video_id", f.video},
                                             {"video_frame_idx", f.video_frame},
                                             {"interval_id", f.interval},
                                             {"interval_frame_idx", f.interval_frame}}));
  for (const char* g : {"point_cloud", "mesh_points", "gt_mesh"})
    VRG_RETURN_IF_ERROR(pred->CreateGroup(sg + "/" + g, nullptr));
  auto put3 = [&](const std::string& name, const std::vector<Vec3f>& v) {
    return pred->WriteArray(sg + "/" + name, {static_cast<int64_t>(v.size()), 3}, ZarrDtype::kF4,
                            v.data(), v.size() * 12);
  };
  const TrackFrame& in = *f.input;
  const Sample& sn = *f.gt;
  VRG_RETURN_IF_ERROR(put3("point_cloud/input_prev_nocs", *f.prev_nocs));
  VRG_RETURN_IF_ERROR(put3("point_cloud/pred_nocs", f.prediction->nocs));
  VRG_RETURN_IF_ERROR(put3("point_cloud/input_points", in.points));
  VRG_RETURN_IF_ERROR(put3("point_cloud/gt_nocs", in.gt_nocs));
  VRG_RETURN_IF_ERROR(pred->WriteArray(sg + "/point_cloud/input_rgb",
                                       {static_cast<int64_t>(in.rgb.size()), 3}, ZarrDtype::kU1,
                                       in.rgb.data(), in.rgb.size() * 3));
  VRG_RETURN_IF_ERROR(put3("mesh_points/pred_nocs_points", *f.query_nocs));
  VRG_RETURN_IF_ERROR(put3("mesh_points/pred_sim_points", f.prediction->surface));
  VRG_RETURN_IF_ERROR(put3("mesh_points/gt_sim_points", in.gt_surface));
  VRG_RETURN_IF_ERROR(put3("mesh_points/gt_nocs_points", *f.gt_nocs_points));
  VRG_RETURN_IF_ERROR(put3("gt_mesh/cloth_verts", sn.verts));
  VRG_RETURN_IF_ERROR(put3("gt_mesh/cloth_nocs_verts", sn.mesh_nocs));
  return pred->WriteArray(sg + "/gt_mesh/cloth_faces_tri",
                          {static_cast<int64_t>(sn.faces.size() / 3), 3}, ZarrDtype::kI4,
                          sn.faces.data(), sn.faces.size() * 4);
}

StatusOr<std::map<std::string, CategoryMetrics>> RunAndScoreModel(
    const std::string& dataset, const std::string& split, const std::string& model_cmd,
    const std::string& predictions_dir, const std::vector<std::string>& categories) {
  std::string dir = predictions_dir;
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
      return Status::IoError(
          pattern + ": cannot create a temporary folder for --model-cmd: " + std::strerror(errno));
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
  const std::string cmd = "export VRG_DATASET=" + quote(dataset) + " VRG_SPLIT=" + quote(split) +
                          " VRG_PREDICTION_DIR=" + quote(dir) + "; " + model_cmd;
  const int rc = std::system(cmd.c_str());
  if (rc != 0)
    return Status::Internal("--model-cmd exited with status " + std::to_string(rc) + ": " +
                            model_cmd);
  std::map<std::string, CategoryMetrics> scores;
  for (const std::string& cat : categories) {
    const std::string pred = dir + "/" + cat + "/prediction.zarr";
    if (!std::filesystem::exists(pred)) continue;
    VRG_ASSIGN_OR_RETURN(scores[cat], ScorePredictions(pred, dataset, cat));
  }
  if (scores.empty())
    return Status::InvalidArgument("--model-cmd wrote no " + dir + "/<Category>/prediction.zarr");
  return scores;
}

StatusOr<CategoryMetrics> ScorePredictions(const std::string& prediction_zarr,
                                           const std::string& dataset,
                                           const std::string& category) {
  VRG_ASSIGN_OR_RETURN(const ZarrStore ds, ZarrStore::Open(dataset, false));
  VRG_ASSIGN_OR_RETURN(const double max_edge, CanonicalBoxUnionMaxEdge(ds, category));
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
    VRG_ASSIGN_OR_RETURN(const std::string b, ReadWholeArray(pz, name, &n));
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
  cm.d_nocs = MeanOfFinite(d_nocs);
  cm.d_chamf_m = MeanOfFinite(d_chamf);
  cm.d_corr_m = MeanOfFinite(d_corr);
  cm.accuracy = Accuracies(d_corr);
  return cm;
}

}  // namespace vrg
