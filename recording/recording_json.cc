#include "recording/recording_json.h"

#include "core/time.h"
#include "sim/model/self_intersection.h"

namespace vrg {

nlohmann::json HandInputJson(const HandInput& h) {
  nlohmann::json joints = nlohmann::json::array();
  for (const HandJointPose& j : h.joints) {
    const Vec3d& t = j.world_from_joint.translation;
    const Quatd& q = j.world_from_joint.rotation;
    joints.push_back({{"p", {t.x, t.y, t.z}},
                      {"q", {q.w, q.x, q.y, q.z}},
                      {"r", j.radius_m},
                      {"valid", j.position_valid},
                      {"orientation_valid", j.orientation_valid},
                      {"tracked", j.tracked}});
  }
  const Vec3d& t = h.world_from_wrist.translation;
  const Quatd& q = h.world_from_wrist.rotation;
  return {{"active", h.active},
          {"time_ns", h.time_ns},
          {"wrist", {{"p", {t.x, t.y, t.z}}, {"q", {q.w, q.x, q.y, q.z}}}},
          {"joints", joints}};
}

nlohmann::json InputRecordJson(const InputRecord& in) {
  return {{"record", "input"},
          {"substep", in.substep},
          {"time_ns", in.time_ns},
          {"left", HandInputJson(in.hands[0])},
          {"right", HandInputJson(in.hands[1])}};
}

nlohmann::json FrameRecordJson(const FrameRecord& f, bool ids_only) {
  nlohmann::json j = {{"record", "frame"},
                      {"index", f.index},
                      {"time_ns", f.time_ns},
                      {"substep", f.substep},
                      {"left_grip_vertex_id", f.grip_vertex_ids[0]},
                      {"right_grip_vertex_id", f.grip_vertex_ids[1]},
                      {"events", nlohmann::json::parse(f.events_json, nullptr, false)}};
  if (ids_only) return j;
  nlohmann::json v = nlohmann::json::array();
  for (const Vec3f& p : f.positions) v.insert(v.end(), {p.x, p.y, p.z});
  j["vertices"] = std::move(v);
  j["left"] = HandInputJson(f.hands[0]);
  j["right"] = HandInputJson(f.hands[1]);
  const Rigid3d& hp = f.headset.world_from_head;
  j["headset"] = {{"valid", f.headset.valid},
                  {"p", {hp.translation.x, hp.translation.y, hp.translation.z}},
                  {"q", {hp.rotation.w, hp.rotation.x, hp.rotation.y, hp.rotation.z}}};
  return j;
}

StatusOr<nlohmann::json> RecordingInfoJson(const RecordingReader& r) {
  const RecordingHeader& h = r.header();
  double duration_s = 0;
  if (r.frames() > 1) {
    VRG_ASSIGN_OR_RETURN(const FrameRecord first, r.ReadFrame(0));
    VRG_ASSIGN_OR_RETURN(const FrameRecord last, r.ReadFrame(r.frames() - 1));
    duration_s = NsToSeconds(last.time_ns - first.time_ns);
  }
  // The exact self-intersection statistic over every frame.
  SelfIntersectionCounter counter(h.garment.faces);
  SelfIntersectionTrack intersections;
  VRG_RETURN_IF_ERROR(r.ForEach([&](const InputRecord*, const FrameRecord* f) {
    if (f) intersections.Add(counter.Count(f->positions).intersecting_edges);
    return Status::Ok();
  }));
  return nlohmann::json{{"path", r.path()},
                        {"format_version", h.format_version},
                        {"episode_id", h.episode_id},
                        {"task", h.task},
                        {"category", CategoryName(h.garment.category)},
                        {"seed", h.seed},
                        {"frames", r.frames()},
                        {"frame_rate_hz", h.frame_rate_hz},
                        {"duration_s", duration_s},
                        {"vertices", h.garment.vertex_count()},
                        {"triangles", h.garment.triangle_count()},
                        {"complete", r.complete()},
                        {"index_rebuilt", r.index_rebuilt()},
                        {"file_bytes", r.file_size()},
                        {"input_source", h.input_source},
                        {"pilot_id", h.pilot_id},
                        {"wall_clock_start", h.wall_clock_start},
                        {"software",
                         {{"version", h.software_version},
                          {"git_hash", h.git_hash},
                          {"bullet_version", h.bullet_version},
                          {"compiler", h.compiler}}},
                        {"self_intersection", intersections.ToJson()},
                        {"episode_metrics", r.episode_metrics()}};
}

std::vector<std::string> PhaseNames(const std::string& events_json) {
  std::vector<std::string> out;
  const nlohmann::json ev = nlohmann::json::parse(events_json, nullptr, false);
  if (!ev.is_array()) return out;
  for (const auto& e : ev) {
    if (e.is_object() && e.value("type", "") == "phase") out.push_back(e.value("name", ""));
  }
  return out;
}

}  // namespace vrg
