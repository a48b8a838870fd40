#include "apps/view_source.h"

#include <filesystem>

#include "recording/recording_json.h"
#include "recording/recording_reader.h"
#include "render/render_group.h"
#include "render/render_store.h"
#include "sim/garment/garment_labels.h"

namespace vrg {
namespace {

namespace fs = std::filesystem;

// The phase each frame of a recording falls in, and the frames where one starts.
void RecordingPhases(const RecordingReader& r, std::vector<std::string>* at,
                     std::vector<int64_t>* starts) {
  std::string phase;
  (void)r.ForEach([&](const InputRecord*, const FrameRecord* f) {
    if (!f) return Status::Ok();
    const std::vector<std::string> names = PhaseNames(f->events_json);
    if (!names.empty()) starts->push_back(static_cast<int64_t>(at->size()));
    for (const std::string& name : names) phase = name;
    at->push_back(phase);
    return Status::Ok();
  });
}

class RecordingSource : public ViewSource {
 public:
  static StatusOr<std::unique_ptr<ViewSource>> Open(const std::string& path,
                                                    const std::string& rig_name,
                                                    const LightsConfig& lights) {
    auto s = std::unique_ptr<RecordingSource>(new RecordingSource());
    VRG_ASSIGN_OR_RETURN(s->reader_, RecordingReader::Open(path));
    if (s->reader_->frames() == 0) return Status::InvalidArgument(path + ": no frames");
    const RecordingHeader& h = s->reader_->header();
    s->name_ = h.episode_id;
    s->frames_ = s->reader_->frames();
    s->rate_hz_ = h.frame_rate_hz;
    s->garment_ = h.garment;
    s->sim_ = h.sim;
    const uint64_t key = VideoKey(h.episode_id);
    s->lights_ = ResolveLights(lights, key);
    s->materials_ = ResolveMaterials(lights, key);
    VRG_ASSIGN_OR_RETURN(const RigConfig rig, LoadRig(rig_name));
    VRG_ASSIGN_OR_RETURN(const FrameRecord first, s->reader_->ReadFrame(0));
    Box3d box;
    for (const Vec3f& p : first.positions) box.Extend(ToDouble(p));
    // The rig's cameras as `render` draws them for this recording (the ring aims at frame 0's box).
    s->cameras_ = ResolveCameras(rig, key, box.Center());
    RecordingPhases(*s->reader_, &s->phase_at_, &s->phase_starts_);
    return std::unique_ptr<ViewSource>(std::move(s));
  }
  StatusOr<FrameRecord> ReadFrame(int64_t k) override { return reader_->ReadFrame(k); }

 private:
  std::unique_ptr<RecordingReader> reader_;
};

// STORE/GROUP or STORE with one render group: the store's path and the group.
StatusOr<std::pair<std::string, std::string>> StoreAndGroup(std::string path) {
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  if (!fs::is_directory(path)) return Status::NotFound(path + ": no such recording or store");
  std::error_code ec;
  const fs::path p(path);
  if (fs::exists(p / ".zattrs", ec)) {  // a group, if its attributes say so
    const std::string parent = p.has_parent_path() ? p.parent_path().string() : ".";
    StatusOr<ZarrStore> store = ZarrStore::Open(parent, false);
    StatusOr<nlohmann::json> attrs =
        store.ok() ? store->ReadAttributes(p.filename().string()) : store.status();
    if (attrs.ok() && attrs->is_object() && attrs->value("schema", "") == "vrg.render/1")
      return std::make_pair(parent, p.filename().string());
  }
  VRG_ASSIGN_OR_RETURN(const ZarrStore store, ZarrStore::Open(path, false));
  const std::vector<std::string> groups = RenderGroups(store);
  if (groups.size() == 1) return std::make_pair(path, groups[0]);
  if (groups.empty()) return Status::InvalidArgument(path + ": no render groups in this store");
  std::string list;
  for (size_t i = 0; i < groups.size(); ++i) list += (i ? ", " : "") + groups[i];
  return Status::InvalidArgument(path + " holds " + std::to_string(groups.size()) +
                                 " render groups (" + list + "); name one: " + path + "/" +
                                 groups[0]);
}

class StoreSource : public ViewSource {
 public:
  static StatusOr<std::unique_ptr<ViewSource>> Open(const std::string& path,
                                                    const LightsConfig& lights) {
    VRG_ASSIGN_OR_RETURN(const auto where, StoreAndGroup(path));
    VRG_ASSIGN_OR_RETURN(const ZarrStore store, ZarrStore::Open(where.first, false));
    VRG_ASSIGN_OR_RETURN(RenderGroup group, RenderGroup::Open(store, where.second));
    auto s = std::unique_ptr<StoreSource>(new StoreSource(std::move(group)));
    VRG_RETURN_IF_ERROR(s->ReadVideo(lights));
    return std::unique_ptr<ViewSource>(std::move(s));
  }

  StatusOr<FrameRecord> ReadFrame(int64_t k) override;
  bool has_images() const override { return true; }
  Status ReadImages(int64_t k, int view, ViewImages* out) override {
    return ReadRenderedView(group_, k, view, out);
  }

 private:
  explicit StoreSource(RenderGroup group) : group_(std::move(group)) {}
  Status ReadVideo(const LightsConfig& lights);
  Status ReadCameras();
  // The garment from the group's recording when it is there (the same garment), else from the
  // store's mesh with its panels inferred and the category's default table.
  Status ReadGarment();
  Status MeshFromStore(Category category);

  RenderGroup group_;
  ZarrArraySpec verts_, grip_, hand_, flags_, time_;
};

Status StoreSource::ReadVideo(const LightsConfig& lights) {
  const nlohmann::json& a = group_.attributes();
  name_ = a.value("episode_id", group_.name());
  frames_ = group_.dims().frames;
  if (frames_ == 0)
    return Status::InvalidArgument(group_.store().path() + "/" + group_.name() +
                                   ": no rendered frames");
  rate_hz_ = a.contains("settings") ? a["settings"].value("fps", 10.0) : 10.0;
  const uint64_t key = a.value("video_key", VideoKey(name_));
  lights_ = ResolveLights(lights, key);
  materials_ = ResolveMaterials(lights, key);
  VRG_ASSIGN_OR_RETURN(verts_, group_.Spec(RenderArray::kVerts));
  VRG_ASSIGN_OR_RETURN(grip_, group_.Spec(RenderArray::kGrip));
  VRG_ASSIGN_OR_RETURN(hand_, group_.Spec(RenderArray::kHandPose));
  VRG_ASSIGN_OR_RETURN(flags_, group_.Spec(RenderArray::kHandFlags));
  VRG_ASSIGN_OR_RETURN(time_, group_.Spec(RenderArray::kTimeNs));
  VRG_RETURN_IF_ERROR(ReadCameras());
  return ReadGarment();
}

Status StoreSource::ReadCameras() {
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec ks, group_.Spec(RenderArray::kCameraK));
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec es, group_.Spec(RenderArray::kCamFromWorld));
  VRG_ASSIGN_OR_RETURN(const std::string kb, group_.Whole(RenderArray::kCameraK, ks));
  VRG_ASSIGN_OR_RETURN(const std::string eb, group_.Whole(RenderArray::kCamFromWorld, es));
  const std::vector<float> K = ChunkValues<float>(kb), E = ChunkValues<float>(eb);
  const RenderStoreDims& d = group_.dims();
  for (int64_t v = 0; v < d.views; ++v) {
    Camera c;
    c.name = "cam" + std::to_string(v);
    c.width = static_cast<int>(d.width), c.height = static_cast<int>(d.height);
    const float* k = &K[9 * v];
    c.fx = k[0], c.cx = k[2], c.fy = k[4], c.cy = k[5];
    const float* e = &E[16 * v];
    const double r[9] = {e[0], e[1], e[2], e[4], e[5], e[6], e[8], e[9], e[10]};
    c.cam_from_world.rotation = MatrixToRotation(r);
    c.cam_from_world.translation = {e[3], e[7], e[11]};
    cameras_.push_back(c);
  }
  return Status::Ok();
}

Status StoreSource::ReadGarment() {
  const nlohmann::json& a = group_.attributes();
  const std::optional<Category> category = ParseCategory(a.value("category", ""));
  if (!category)
    return Status::AtField(StatusCode::kDataLoss,
                           group_.store().path() + "/" + group_.name() + "/.zattrs", "category",
                           "not a garment category");
  const std::string recording = a.value("recording", "");
  const std::string hash =
      a.contains("settings") ? a["settings"].value("recording_garment_hash", "") : "";
  StatusOr<std::unique_ptr<RecordingReader>> reader =
      recording.empty() ? StatusOr<std::unique_ptr<RecordingReader>>(Status::NotFound(""))
                        : RecordingReader::Open(recording);
  if (!reader.ok() || (*reader)->header().garment_hash != hash) {
    notes_.push_back("the group's recording " + (recording.empty() ? "(none)" : recording) +
                     (reader.ok() ? " has another garment" : " is not here") +
                     ": drawing the store's mesh, its panels inferred, on the default table");
    return MeshFromStore(*category);
  }
  garment_ = (*reader)->header().garment;
  sim_ = (*reader)->header().sim;
  // The recording's phases at the rendered frames.
  std::vector<std::string> at;
  std::vector<int64_t> starts;
  RecordingPhases(**reader, &at, &starts);
  const nlohmann::json& src = a["source_frame_indices"];
  for (int64_t k = 0; k < frames_; ++k) {
    const int64_t f = src[k].is_number_integer() ? src[k].get<int64_t>() : -1;
    phase_at_.push_back(f >= 0 && f < static_cast<int64_t>(at.size()) ? at[f] : "");
    if (k == 0 ? !phase_at_[0].empty() : phase_at_[k] != phase_at_[k - 1])
      phase_starts_.push_back(k);
  }
  return Status::Ok();
}

Status StoreSource::MeshFromStore(Category category) {
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec fs_, group_.Spec(RenderArray::kFaces));
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec ns, group_.Spec(RenderArray::kMeshNocs));
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec rs, group_.Spec(RenderArray::kMeshRest));
  VRG_ASSIGN_OR_RETURN(const std::string fb, group_.Whole(RenderArray::kFaces, fs_));
  VRG_ASSIGN_OR_RETURN(const std::string nb, group_.Whole(RenderArray::kMeshNocs, ns));
  VRG_ASSIGN_OR_RETURN(const std::string rb, group_.Whole(RenderArray::kMeshRest, rs));
  const std::vector<int32_t> faces = ChunkValues<int32_t>(fb);
  const std::vector<float> nocs = ChunkValues<float>(nb), rest = ChunkValues<float>(rb);
  const int64_t n = group_.dims().vertices;
  GarmentAsset& g = garment_;
  g.category = category;
  g.source = "imported";
  for (int64_t i = 0; i < n; ++i) {
    g.rest_positions.push_back({rest[3 * i], rest[3 * i + 1], rest[3 * i + 2]});
    g.nocs.push_back({nocs[3 * i], nocs[3 * i + 1], nocs[3 * i + 2]});
  }
  for (size_t t = 0; t + 2 < faces.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      if (faces[t + k] < 0 || faces[t + k] >= n)
        return Status::DataLoss(group_.Path(RenderArray::kFaces) + ": triangle " +
                                std::to_string(t / 3) + " refers to vertex " +
                                std::to_string(faces[t + k]) + " of " + std::to_string(n));
    }
    g.faces.push_back({faces[t], faces[t + 1], faces[t + 2]});
  }
  InferGarmentLabels(&g);
  sim_ = DefaultClothSimOptions(category);
  return Status::Ok();
}

StatusOr<FrameRecord> StoreSource::ReadFrame(int64_t k) {
  FrameRecord f;
  f.index = static_cast<uint32_t>(k);
  VRG_ASSIGN_OR_RETURN(const std::string vb, group_.Frame(RenderArray::kVerts, verts_, k));
  const std::vector<float> verts = ChunkValues<float>(vb);
  for (size_t i = 0; i + 2 < verts.size(); i += 3)
    f.positions.push_back({verts[i], verts[i + 1], verts[i + 2]});
  VRG_ASSIGN_OR_RETURN(const std::string gb, group_.Frame(RenderArray::kGrip, grip_, k));
  const std::vector<int32_t> grip = ChunkValues<int32_t>(gb);
  for (int hand = 0; hand < 2; ++hand) {
    for (int j = 0; j < 8 && grip[hand * 8 + j] >= 0; ++j)
      f.grip_vertex_ids[hand].push_back(grip[hand * 8 + j]);
    if (f.grip_vertex_ids[hand].empty()) f.grip_vertex_ids[hand] = {-1};
  }
  VRG_ASSIGN_OR_RETURN(const std::string hb, group_.Frame(RenderArray::kHandPose, hand_, k));
  VRG_ASSIGN_OR_RETURN(const std::string lb, group_.Frame(RenderArray::kHandFlags, flags_, k));
  const std::vector<float> pose = ChunkValues<float>(hb);
  const std::vector<uint8_t> flags = ChunkValues<uint8_t>(lb);
  for (int hand = 0; hand < 2; ++hand) {
    HandInput& h = f.hands[hand];
    for (int j = 0; j < kNumHandJoints; ++j) {
      const float* p = &pose[(hand * kNumHandJoints + j) * 8];
      const uint8_t fl = flags[hand * kNumHandJoints + j];
      HandJointPose& jp = h.joints[j];
      jp.world_from_joint.translation = {p[0], p[1], p[2]};
      jp.world_from_joint.rotation = Quatd{p[3], p[4], p[5], p[6]};
      jp.radius_m = p[7];
      jp.position_valid = fl & 1, jp.orientation_valid = fl & 2, jp.tracked = fl & 4;
      h.active |= (fl & 8) != 0;
    }
    h.world_from_wrist = h.joints[kWrist].world_from_joint;
  }
  VRG_ASSIGN_OR_RETURN(const std::string tb, group_.Frame(RenderArray::kTimeNs, time_, k));
  f.time_ns = ChunkValues<int64_t>(tb)[0];
  return f;
}

}  // namespace

Status ViewSource::ReadImages(int64_t, int, ViewImages*) {
  return Status::InvalidArgument("a recording has no stored images");
}

StatusOr<std::unique_ptr<ViewSource>> ViewSource::Open(const std::string& path,
                                                       const std::string& rig,
                                                       const std::string& lights) {
  VRG_ASSIGN_OR_RETURN(const LightsConfig lights_config, LoadLights(lights));
  if (fs::is_directory(path)) return StoreSource::Open(path, lights_config);
  return RecordingSource::Open(path, rig, lights_config);
}

}  // namespace vrg
