#include "dataset/episode_gltf.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/file_util.h"
#include "core/options.h"
#include "recording/recording_reader.h"
#include "render/render_store.h"

namespace vrg {
namespace {

using tinygltf::Value;

template <typename T>
int AddView(tinygltf::Model* m, const std::vector<T>& data, int target = 0) {
  tinygltf::Buffer& buf = m->buffers[0];
  while (buf.data.size() % 4) buf.data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.data.size();
  view.byteLength = data.size() * sizeof(T);
  if (target) view.target = target;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  buf.data.insert(buf.data.end(), bytes, bytes + view.byteLength);
  m->bufferViews.push_back(view);
  return static_cast<int>(m->bufferViews.size()) - 1;
}

// An accessor over a new view of `data` (`components` floats per element), with min/max when
// `bounds` (required for POSITION and animation inputs).
int AddFloats(tinygltf::Model* m, const std::vector<float>& data, int type, int components,
              bool bounds, int target = 0) {
  tinygltf::Accessor a;
  a.bufferView = AddView(m, data, target);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  a.count = data.size() / components;
  if (bounds && a.count > 0) {
    a.minValues.assign(components, INFINITY);
    a.maxValues.assign(components, -INFINITY);
    for (size_t i = 0; i < data.size(); ++i) {
      a.minValues[i % components] = std::min<double>(a.minValues[i % components], data[i]);
      a.maxValues[i % components] = std::max<double>(a.maxValues[i % components], data[i]);
    }
  }
  m->accessors.push_back(a);
  return static_cast<int>(m->accessors.size()) - 1;
}

// An index accessor (uint16 or uint32 triangles) over a new view.
template <typename T>
int AddIndices(tinygltf::Model* m, const std::vector<T>& indices) {
  tinygltf::Accessor a;
  a.bufferView = AddView(m, indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  a.componentType = sizeof(T) == 2 ? TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT
                                   : TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  a.type = TINYGLTF_TYPE_SCALAR;
  a.count = indices.size();
  m->accessors.push_back(a);
  return static_cast<int>(m->accessors.size()) - 1;
}

struct EpisodeFrames {
  std::vector<int64_t> selected;  // the recording's frame indices
  std::vector<FrameRecord> frames;
  std::vector<float> times_s;
};

StatusOr<EpisodeFrames> ReadSelectedFrames(const RecordingReader& r, const EpisodeGltfOptions& o) {
  std::vector<int64_t> times;
  VRG_RETURN_IF_ERROR(r.ForEach([&](const InputRecord*, const FrameRecord* f) {
    if (f) times.push_back(f->time_ns);
    return Status::Ok();
  }));
  const std::vector<int64_t> selected = SelectFrames(times, o.fps);
  if (selected.empty()) return Status::InvalidArgument(r.path() + ": no frames");
  if (static_cast<int>(selected.size()) > o.max_frames) {
    return Status::InvalidArgument(r.path() + ": " + std::to_string(selected.size()) +
                                   " frames at " + FormatNumber(o.fps) + " fps, more than " +
                                   std::to_string(o.max_frames) + " morph targets (lower --fps)");
  }
  EpisodeFrames out;
  out.selected = selected;
  for (int64_t i : selected) {
    VRG_ASSIGN_OR_RETURN(FrameRecord f, r.ReadFrame(i));
    out.times_s.push_back(static_cast<float>(NsToSeconds(f.time_ns - times[selected[0]])));
    out.frames.push_back(std::move(f));
  }
  return out;
}

// The garment: base mesh (frame 0), one morph target per frame, the weights' animation.
void AddGarment(const RecordingHeader& h, const EpisodeFrames& e, int time_input,
                tinygltf::Model* m) {
  const GarmentAsset& g = h.garment;
  const size_t n = g.rest_positions.size(), frames = e.frames.size();
  std::vector<float> base(3 * n), colour(3 * n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& p = e.frames[0].positions[i];
    base[3 * i] = p.x, base[3 * i + 1] = p.y, base[3 * i + 2] = p.z;
    const Panel panel = g.vertex_panel[i];
    const Vec3d c = panel == Panel::kBack    ? Vec3d(0.95, 0.50, 0.10)
                    : panel == Panel::kFront ? Vec3d(0.16, 0.55, 0.16)
                                             : Vec3d(0.55, 0.52, 0.13);
    colour[3 * i] = float(c.x), colour[3 * i + 1] = float(c.y), colour[3 * i + 2] = float(c.z);
  }
  std::vector<uint32_t> indices;
  for (const auto& f : g.faces)
    for (int32_t v : f) indices.push_back(static_cast<uint32_t>(v));
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] =
      AddFloats(m, base, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["COLOR_0"] =
      AddFloats(m, colour, TINYGLTF_TYPE_VEC3, 3, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.indices = AddIndices(m, indices);
  prim.material = 0;
  for (size_t k = 0; k < frames; ++k) {
    std::vector<float> d(3 * n);
    for (size_t i = 0; i < n; ++i) {
      const Vec3f& p = e.frames[k].positions[i];
      d[3 * i] = p.x - base[3 * i], d[3 * i + 1] = p.y - base[3 * i + 1],
            d[3 * i + 2] = p.z - base[3 * i + 2];
    }
    prim.targets.push_back(
        {{"POSITION", AddFloats(m, d, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER)}});
  }
  tinygltf::Mesh mesh;
  mesh.name = h.episode_id;
  mesh.primitives.push_back(prim);
  mesh.weights.assign(frames, 0.0);
  mesh.weights[0] = 1;
  m->meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = static_cast<int>(m->meshes.size()) - 1;
  node.name = "garment";
  m->nodes.push_back(node);
  // Weights: frame k's target at 1 at its time, the others 0.
  std::vector<float> weights(frames * frames, 0.f);
  for (size_t k = 0; k < frames; ++k) weights[k * frames + k] = 1;
  tinygltf::AnimationSampler s;
  s.input = time_input;
  s.output = AddFloats(m, weights, TINYGLTF_TYPE_SCALAR, 1, false);
  s.interpolation = "LINEAR";
  tinygltf::Animation& a = m->animations[0];
  a.samplers.push_back(s);
  tinygltf::AnimationChannel c;
  c.sampler = static_cast<int>(a.samplers.size()) - 1;
  c.target_node = static_cast<int>(m->nodes.size()) - 1;
  c.target_path = "weights";
  a.channels.push_back(c);
}

// A unit octahedron, the joints' shape.
int AddJointMesh(tinygltf::Model* m) {
  const std::vector<float> p = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  const std::vector<uint16_t> f = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                   2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] =
      AddFloats(m, p, TINYGLTF_TYPE_VEC3, 3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.indices = AddIndices(m, f);
  prim.material = 1;
  tinygltf::Mesh mesh;
  mesh.name = "joint";
  mesh.primitives.push_back(prim);
  m->meshes.push_back(mesh);
  return static_cast<int>(m->meshes.size()) - 1;
}

// One node per hand joint, animated: translation, rotation (x, y, z, w) and scale (the radius, 0
// while the hand has no data or the joint no position).
void AddHands(const EpisodeFrames& e, int time_input, tinygltf::Model* m, int64_t* nodes) {
  const int mesh = AddJointMesh(m);
  tinygltf::Animation& a = m->animations[0];
  for (int h = 0; h < 2; ++h) {
    for (int j = 0; j < kNumHandJoints; ++j) {
      std::vector<float> t, r, s;
      for (const FrameRecord& f : e.frames) {
        const HandInput& hand = f.hands[h];
        const HandJointPose& joint = hand.joints[j];
        const Vec3d& p = joint.world_from_joint.translation;
        const Quatd& q = joint.world_from_joint.rotation;
        t.insert(t.end(), {float(p.x), float(p.y), float(p.z)});
        r.insert(r.end(), {float(q.x), float(q.y), float(q.z), float(q.w)});
        const float radius = hand.active && joint.position_valid ? float(joint.radius_m) : 0.f;
        s.insert(s.end(), {radius, radius, radius});
      }
      tinygltf::Node node;
      node.mesh = mesh;
      node.name = std::string(h == 0 ? "left_" : "right_") + std::to_string(j);
      m->nodes.push_back(node);
      const int target = static_cast<int>(m->nodes.size()) - 1;
      const std::pair<const char*, std::pair<const std::vector<float>*, int>> channels[] = {
          {"translation", {&t, 3}}, {"rotation", {&r, 4}}, {"scale", {&s, 3}}};
      for (const auto& [path, values] : channels) {
        tinygltf::AnimationSampler sampler;
        sampler.input = time_input;
        sampler.output = AddFloats(m, *values.first,
                                   values.second == 4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
                                   values.second, false);
        sampler.interpolation = "LINEAR";
        a.samplers.push_back(sampler);
        tinygltf::AnimationChannel c;
        c.sampler = static_cast<int>(a.samplers.size()) - 1;
        c.target_node = target;
        c.target_path = path;
        a.channels.push_back(c);
      }
      ++*nodes;
    }
  }
}

void AddMaterials(tinygltf::Model* m) {
  tinygltf::Material cloth;
  cloth.name = "garment";
  cloth.doubleSided = true;
  cloth.pbrMetallicRoughness.metallicFactor = 0;
  cloth.pbrMetallicRoughness.roughnessFactor = 0.9;
  tinygltf::Material skin = cloth;
  skin.name = "hand";
  skin.pbrMetallicRoughness.baseColorFactor = {0.85, 0.68, 0.58, 1};
  m->materials = {cloth, skin};
}

}  // namespace

Status EpisodeGltfOptions::Check() const {
  VRG_RETURN_IF_ERROR(
      CheckOption(fps > 0 && fps <= 240, "EpisodeGltfOptions.fps", "must be in (0, 240]"));
  return CheckOptionRange("EpisodeGltfOptions.max_frames", max_frames, 1, 100000);
}

StatusOr<EpisodeGltfReport> ExportEpisodeGltf(const std::string& recording_path,
                                              const std::string& out_path,
                                              const EpisodeGltfOptions& o) {
  VRG_RETURN_IF_ERROR(o.Check());
  VRG_ASSIGN_OR_RETURN(const std::unique_ptr<RecordingReader> reader,
                       RecordingReader::Open(recording_path));
  VRG_ASSIGN_OR_RETURN(const EpisodeFrames e, ReadSelectedFrames(*reader, o));
  const RecordingHeader& h = reader->header();
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "VR-Garment episode export";
  m.buffers.resize(1);
  m.animations.resize(1);
  m.animations[0].name = h.episode_id;
  AddMaterials(&m);
  const int time_input = AddFloats(&m, e.times_s, TINYGLTF_TYPE_SCALAR, 1, true);
  AddGarment(h, e, time_input, &m);
  EpisodeGltfReport report;
  if (o.hands) AddHands(e, time_input, &m, &report.hand_nodes);
  m.buffers[0].data.resize((m.buffers[0].data.size() + 3) / 4 * 4, 0);
  Value::Object extras;
  extras["episode_id"] = Value(h.episode_id);
  extras["recording"] = Value(recording_path);
  extras["fps"] = Value(o.fps);
  extras["frames"] = Value(static_cast<int>(e.frames.size()));
  Value::Array source;
  for (int64_t i : e.selected) source.push_back(Value(static_cast<int>(i)));
  extras["source_frame_indices"] = Value(source);
  m.meshes[0].extras = Value(Value::Object{{"vrgarment", Value(extras)}});
  tinygltf::Scene scene;
  for (size_t i = 0; i < m.nodes.size(); ++i) scene.nodes.push_back(static_cast<int>(i));
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true))
    return Status::Internal(out_path + ": tinygltf failed to encode the episode");
  const std::string bytes = out.str();
  VRG_RETURN_IF_ERROR(WriteFileAtomic(out_path, bytes));
  report.frames = static_cast<int64_t>(e.frames.size());
  report.vertices = static_cast<int64_t>(h.garment.rest_positions.size());
  report.duration_s = e.times_s.back();
  report.bytes = bytes.size();
  return report;
}

}  // namespace vrg
