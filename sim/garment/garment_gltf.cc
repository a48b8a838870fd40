#include "sim/garment/garment_gltf.h"

#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/file_util.h"
#include "core/options.h"
#include "sim/garment/garment_generator.h"

namespace vrg {
namespace {

constexpr const char* kExtrasKey = "vrgarment";

using tinygltf::Value;

// ---- writing ----

template <typename T>
int AddBufferView(tinygltf::Model* m, const std::vector<T>& data, int target) {
  tinygltf::Buffer& buf = m->buffers[0];
  // Every view starts 4-byte aligned (glTF requires it for vertex attributes).
  while (buf.data.size() % 4) buf.data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.data.size();
  view.byteLength = data.size() * sizeof(T);
  view.target = target;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  buf.data.insert(buf.data.end(), bytes, bytes + view.byteLength);
  m->bufferViews.push_back(view);
  return static_cast<int>(m->bufferViews.size()) - 1;
}

int AddAccessor(tinygltf::Model* m, int view, int component_type, int type, size_t count) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component_type;
  a.type = type;
  a.count = count;
  m->accessors.push_back(a);
  return static_cast<int>(m->accessors.size()) - 1;
}

Value Vec3Value(const Vec3d& v) { return Value(Value::Array{Value(v.x), Value(v.y), Value(v.z)}); }

Value NamesValue(int n, const char* (*name)(int)) {
  Value::Array a;
  for (int i = 0; i < n; ++i) a.push_back(Value(std::string(name(i))));
  return Value(a);
}

Value ExtrasValue(const GarmentAsset& g) {
  Value::Object o;
  o["format"] = Value(std::string("vrgarment.garment"));
  o["format_version"] = Value(kGarmentFormatVersion);
  o["category"] = Value(std::string(CategoryName(g.category)));
  o["source"] = Value(g.source);
  if (g.seed) o["seed"] = Value(std::to_string(*g.seed));
  if (g.source == "procedural") o["generator_version"] = Value(kGarmentGeneratorVersion);
  Value::Object params;
  for (const auto& [k, v] : g.params) params[k] = Value(v);
  o["params"] = Value(params);
  o["layer_gap_m"] = Value(g.layer_gap_m);
  o["nocs_shape"] = Value(std::string(NocsShapeName(g.nocs_shape())));
  Value::Object box;
  box["min"] = Vec3Value(g.canonical_box.min);
  box["max"] = Vec3Value(g.canonical_box.max);
  o["canonical_box"] = Value(box);
  Value::Object nocs;
  nocs["center"] = Vec3Value(g.canonical_box.Center());
  nocs["scale"] = Value(1.0 / g.canonical_box.MaxEdge());
  o["nocs"] = Value(nocs);
  o["panel_names"] = NamesValue(kNumPanels, [](int i) { return PanelName(static_cast<Panel>(i)); });
  o["region_names"] =
      NamesValue(kNumRegions, [](int i) { return RegionName(static_cast<Region>(i)); });
  return Value(o);
}

// ---- reading ----

struct Reader {
  const std::string& file;
  const tinygltf::Model& model;

  Status Error(const std::string& field, const std::string& what) const {
    return Status::AtField(StatusCode::kDataLoss, file, field, what);
  }

  // The bytes of accessor `index` as `components` values of `component_type` per element.
  template <typename T>
  StatusOr<std::vector<T>> Read(int index, int component_type, int components,
                                const std::string& field) const {
    if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
      return Error(field, "accessor index " + std::to_string(index) + " out of range");
    }
    const tinygltf::Accessor& a = model.accessors[index];
    const std::string af = "accessors[" + std::to_string(index) + "]";
    if (a.componentType != component_type) {
      return Error(af + ".componentType", "expected " + std::to_string(component_type) + ", got " +
                                              std::to_string(a.componentType));
    }
    if (tinygltf::GetNumComponentsInType(a.type) != components) {
      return Error(af + ".type", "expected " + std::to_string(components) + " components");
    }
    if (a.sparse.isSparse) return Error(af + ".sparse", "sparse accessors are not supported");
    if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size())) {
      return Error(af + ".bufferView", "missing or out of range");
    }
    const tinygltf::BufferView& v = model.bufferViews[a.bufferView];
    if (v.buffer < 0 || v.buffer >= static_cast<int>(model.buffers.size())) {
      return Error("bufferViews[" + std::to_string(a.bufferView) + "].buffer", "out of range");
    }
    const std::vector<unsigned char>& data = model.buffers[v.buffer].data;
    const size_t elem = sizeof(T) * components;
    const size_t stride = v.byteStride ? v.byteStride : elem;
    const size_t start = v.byteOffset + a.byteOffset;
    if (a.count > 0 && (start + (a.count - 1) * stride + elem > v.byteOffset + v.byteLength ||
                        v.byteOffset + v.byteLength > data.size())) {
      return Error(af, "reads past the end of its buffer view or buffer");
    }
    std::vector<T> out(a.count * components);
    for (size_t i = 0; i < a.count; ++i) {
      std::memcpy(&out[i * components], data.data() + start + i * stride, elem);
    }
    return out;
  }

  StatusOr<std::vector<uint32_t>> Indices(int index, const std::string& field) const {
    if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
      return Error(field, "accessor index " + std::to_string(index) + " out of range");
    }
    switch (model.accessors[index].componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return Read<uint32_t>(index, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, 1, field);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        VRG_ASSIGN_OR_RETURN(
            auto v, Read<uint16_t>(index, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 1, field));
        return std::vector<uint32_t>(v.begin(), v.end());
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        VRG_ASSIGN_OR_RETURN(auto v,
                             Read<uint8_t>(index, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, 1, field));
        return std::vector<uint32_t>(v.begin(), v.end());
      }
      default:
        return Error(field, "index component type must be unsigned byte/short/int");
    }
  }
};

// External buffers and images may only come from the glTF file's own folder (or below it): a URI
// that resolves elsewhere ("../../etc/passwd", an absolute path) is refused without looking at it.
bool FsExists(const std::string& file, void* folder) {
  // Outside the folder: "exists", so that reading it fails with a clear error and nothing about
  // the file (not even its existence) is revealed.
  if (!PathInsideFolder(file, *static_cast<const std::string*>(folder))) return true;
  return tinygltf::FileExists(file, nullptr);
}

std::string FsExpand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion

bool FsRead(std::vector<unsigned char>* out, std::string* err, const std::string& file,
            void* folder) {
  if (!PathInsideFolder(file, *static_cast<const std::string*>(folder))) {
    if (err) *err += "URI '" + file + "' lies outside the glTF file's folder; refused\n";
    return false;
  }
  return tinygltf::ReadWholeFile(out, err, file, nullptr);
}

bool FsWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not allowed while reading a garment\n";
  return false;
}

StatusOr<tinygltf::Model> LoadModel(const std::string& path) {
  VRG_ASSIGN_OR_RETURN(const std::string bytes, ReadFileToString(path));
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  std::string base_dir = std::filesystem::path(path).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  loader.SetFsCallbacks({&FsExists, &FsExpand, &FsRead, &FsWrite, &base_dir});
  bool ok;
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(bytes.data()),
                                     static_cast<unsigned int>(bytes.size()), base_dir);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                    static_cast<unsigned int>(bytes.size()), base_dir);
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    return Status::DataLoss(
        path + ": not a readable glTF file: " + (err.empty() ? std::string("unknown error") : err));
  }
  return model;
}

StatusOr<double> GetNumber(const Reader& r, const Value& o, const std::string& key,
                           const std::string& field) {
  if (!o.Has(key) || !o.Get(key).IsNumber()) return r.Error(field + "." + key, "missing number");
  return o.Get(key).GetNumberAsDouble();
}

StatusOr<Vec3d> GetVec3(const Reader& r, const Value& o, const std::string& key,
                        const std::string& field) {
  const std::string f = field + "." + key;
  if (!o.Has(key) || !o.Get(key).IsArray() || o.Get(key).ArrayLen() != 3) {
    return r.Error(f, "expected an array of 3 numbers");
  }
  Vec3d v;
  for (int i = 0; i < 3; ++i) {
    if (!o.Get(key).Get(i).IsNumber()) return r.Error(f, "expected an array of 3 numbers");
    v[i] = o.Get(key).Get(i).GetNumberAsDouble();
  }
  return v;
}

// glTF node transform (matrix, or T * R * S) as a column-major 4x4.
std::array<double, 16> NodeMatrix(const tinygltf::Node& n) {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (n.matrix.size() == 16) {
    std::copy(n.matrix.begin(), n.matrix.end(), m.begin());
    return m;
  }
  double qx = 0, qy = 0, qz = 0, qw = 1;
  if (n.rotation.size() == 4)
    qx = n.rotation[0], qy = n.rotation[1], qz = n.rotation[2], qw = n.rotation[3];
  const double s[3] = {n.scale.size() == 3 ? n.scale[0] : 1, n.scale.size() == 3 ? n.scale[1] : 1,
                       n.scale.size() == 3 ? n.scale[2] : 1};
  const double r[9] = {
      1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy + qz * qw),     2 * (qx * qz - qy * qw),
      2 * (qx * qy - qz * qw),     1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz + qx * qw),
      2 * (qx * qz + qy * qw),     2 * (qy * qz - qx * qw),     1 - 2 * (qx * qx + qy * qy)};
  for (int c = 0; c < 3; ++c) {
    for (int row = 0; row < 3; ++row) m[c * 4 + row] = r[c * 3 + row] * s[c];
  }
  if (n.translation.size() == 3) {
    for (int row = 0; row < 3; ++row) m[12 + row] = n.translation[row];
  }
  return m;
}

std::array<double, 16> Multiply(const std::array<double, 16>& a, const std::array<double, 16>& b) {
  std::array<double, 16> c{};
  for (int col = 0; col < 4; ++col) {
    for (int row = 0; row < 4; ++row) {
      for (int k = 0; k < 4; ++k) c[col * 4 + row] += a[k * 4 + row] * b[col * 4 + k];
    }
  }
  return c;
}

Status AppendMesh(const Reader& r, int mesh_index, const std::array<double, 16>& m,
                  TriangleSoup* soup) {
  if (mesh_index < 0 || mesh_index >= static_cast<int>(r.model.meshes.size())) {
    return r.Error("nodes[].mesh", "mesh index " + std::to_string(mesh_index) + " out of range");
  }
  const tinygltf::Mesh& mesh = r.model.meshes[mesh_index];
  for (size_t p = 0; p < mesh.primitives.size(); ++p) {
    const tinygltf::Primitive& prim = mesh.primitives[p];
    const std::string pf =
        "meshes[" + std::to_string(mesh_index) + "].primitives[" + std::to_string(p) + "]";
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
      return r.Error(pf + ".mode",
                     "only triangles (mode 4) are supported, got " + std::to_string(prim.mode));
    }
    auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) return r.Error(pf + ".attributes", "no POSITION");
    VRG_ASSIGN_OR_RETURN(const std::vector<float> pos,
                         r.Read<float>(pos_it->second, TINYGLTF_COMPONENT_TYPE_FLOAT, 3,
                                       pf + ".attributes.POSITION"));
    const size_t count = pos.size() / 3;
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      VRG_ASSIGN_OR_RETURN(idx, r.Indices(prim.indices, pf + ".indices"));
    } else {
      idx.resize(count);
      for (size_t i = 0; i < count; ++i) idx[i] = static_cast<uint32_t>(i);
    }
    if (idx.size() % 3) return r.Error(pf + ".indices", "count is not a multiple of 3");
    const int32_t base = static_cast<int32_t>(soup->positions.size());
    for (size_t i = 0; i < count; ++i) {
      const double x = pos[3 * i], y = pos[3 * i + 1], z = pos[3 * i + 2];
      soup->positions.push_back(ToFloat(Vec3d(m[0] * x + m[4] * y + m[8] * z + m[12],
                                              m[1] * x + m[5] * y + m[9] * z + m[13],
                                              m[2] * x + m[6] * y + m[10] * z + m[14])));
    }
    for (size_t i = 0; i < idx.size(); i += 3) {
      for (int k = 0; k < 3; ++k) {
        if (idx[i + k] >= count) {
          return r.Error(pf + ".indices", "index " + std::to_string(idx[i + k]) + " at position " +
                                              std::to_string(i + k) + " exceeds the " +
                                              std::to_string(count) + " vertices");
        }
      }
      soup->faces.push_back({base + static_cast<int32_t>(idx[i]),
                             base + static_cast<int32_t>(idx[i + 1]),
                             base + static_cast<int32_t>(idx[i + 2])});
    }
  }
  return Status::Ok();
}

Status AppendNode(const Reader& r, int node, const std::array<double, 16>& parent, int depth,
                  TriangleSoup* soup) {
  if (node < 0 || node >= static_cast<int>(r.model.nodes.size()) || depth > 64) {
    return r.Error("nodes", "node " + std::to_string(node) + " out of range or cyclic");
  }
  const tinygltf::Node& n = r.model.nodes[node];
  const std::array<double, 16> m = Multiply(parent, NodeMatrix(n));
  if (n.mesh >= 0) VRG_RETURN_IF_ERROR(AppendMesh(r, n.mesh, m, soup));
  for (int child : n.children) VRG_RETURN_IF_ERROR(AppendNode(r, child, m, depth + 1, soup));
  return Status::Ok();
}

}  // namespace

StatusOr<std::string> EncodeGarmentGlb(const GarmentAsset& g) {
  const size_t n = g.rest_positions.size();
  if (g.nocs.size() != n || g.vertex_panel.size() != n || g.vertex_region.size() != n ||
      g.twin.size() != n || (!g.worn_positions.empty() && g.worn_positions.size() != n)) {
    return Status::Internal("garment asset arrays have inconsistent lengths");
  }
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator =
      "VR-Garment garment writer (format " + std::to_string(kGarmentFormatVersion) + ")";
  m.buffers.resize(1);

  std::vector<uint32_t> indices;
  indices.reserve(3 * g.faces.size());
  for (const auto& f : g.faces) {
    for (int32_t i : f) indices.push_back(static_cast<uint32_t>(i));
  }
  std::vector<uint8_t> labels(4 * n, 0);
  std::vector<float> twin(n);
  for (size_t i = 0; i < n; ++i) {
    labels[4 * i] = static_cast<uint8_t>(g.vertex_panel[i]);
    labels[4 * i + 1] = static_cast<uint8_t>(g.vertex_region[i]);
    twin[i] = static_cast<float>(g.twin[i]);
  }

  const int pos = AddAccessor(&m, AddBufferView(&m, g.rest_positions, TINYGLTF_TARGET_ARRAY_BUFFER),
                              TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  Box3d bounds;
  for (const Vec3f& p : g.rest_positions) bounds.Extend(ToDouble(p));
  if (n) {
    m.accessors[pos].minValues = {bounds.min.x, bounds.min.y, bounds.min.z};
    m.accessors[pos].maxValues = {bounds.max.x, bounds.max.y, bounds.max.z};
  }
  const int nocs = AddAccessor(&m, AddBufferView(&m, g.nocs, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  const int worn =
      g.worn_positions.empty()
          ? -1
          : AddAccessor(&m, AddBufferView(&m, g.worn_positions, TINYGLTF_TARGET_ARRAY_BUFFER),
                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  const int lab = AddAccessor(&m, AddBufferView(&m, labels, TINYGLTF_TARGET_ARRAY_BUFFER),
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, n);
  const int tw = AddAccessor(&m, AddBufferView(&m, twin, TINYGLTF_TARGET_ARRAY_BUFFER),
                             TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, n);
  const int idx =
      AddAccessor(&m, AddBufferView(&m, indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, indices.size());
  m.buffers[0].data.resize((m.buffers[0].data.size() + 3) / 4 * 4, 0);

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.indices = idx;
  prim.attributes["POSITION"] = pos;
  prim.attributes["_NOCS"] = nocs;
  if (worn >= 0) prim.attributes["_WORN"] = worn;
  prim.attributes["_LABELS"] = lab;
  prim.attributes["_TWIN"] = tw;
  tinygltf::Mesh mesh;
  mesh.name = std::string(CategoryName(g.category)) + (g.seed ? "_" + std::to_string(*g.seed) : "");
  mesh.primitives.push_back(prim);
  Value::Object extras;
  extras[kExtrasKey] = ExtrasValue(g);
  mesh.extras = Value(extras);
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = mesh.name;
  // glTF is y-up with the front facing +z: the node turns the canonical frame (z-up, front -y)
  // into it, (x, y, z) -> (x, z, -y), exactly (column-major, entries 0 and +-1). The vertex data
  // stays canonical.
  node.matrix = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1};
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&m, out, /*prettyPrint=*/false, /*writeBinary=*/true)) {
    return Status::Internal("tinygltf failed to encode the garment");
  }
  return out.str();
}

Status WriteGarmentGlb(const GarmentAsset& asset, const std::string& path) {
  VRG_ASSIGN_OR_RETURN(const std::string bytes, EncodeGarmentGlb(asset));
  return WriteFileAtomic(path, bytes);
}

namespace {

// The garment's own fields from the mesh's extras object `x` (at field path `ef`).
Status ReadGarmentExtras(const Reader& r, const Value& x, const std::string& ef,
                         int* format_version, NocsShape* nocs_shape, GarmentAsset* out) {
  GarmentAsset& g = *out;
  VRG_ASSIGN_OR_RETURN(const double version, GetNumber(r, x, "format_version", ef));
  if (version != 1 && version != 2 && version != kGarmentFormatVersion) {
    return r.Error(ef + ".format_version", "unsupported version " + FormatNumber(version) +
                                               " (this build reads 1 to " +
                                               std::to_string(kGarmentFormatVersion) + ")");
  }
  *format_version = static_cast<int>(version);
  if (version >= 2) {
    const std::string shape = x.Has("nocs_shape") && x.Get("nocs_shape").IsString()
                                  ? x.Get("nocs_shape").Get<std::string>()
                                  : "";
    if (shape != "worn" && shape != "flat")
      return r.Error(ef + ".nocs_shape", "expected \"worn\" or \"flat\"");
    *nocs_shape = *ParseNocsShape(shape);
  }
  if (!x.Has("category") || !x.Get("category").IsString()) {
    return r.Error(ef + ".category", "missing string");
  }
  const std::string category = x.Get("category").Get<std::string>();
  const auto parsed = ParseCategory(category);
  if (!parsed) return r.Error(ef + ".category", "unknown category \"" + category + "\"");
  g.category = *parsed;
  if (!x.Has("source") || !x.Get("source").IsString()) return r.Error(ef + ".source", "missing");
  g.source = x.Get("source").Get<std::string>();
  if (g.source != "procedural" && g.source != "imported")
    return r.Error(ef + ".source", "expected \"procedural\" or \"imported\"");
  if (x.Has("seed")) {
    const Value& s = x.Get("seed");
    const std::string text = s.IsString() ? s.Get<std::string>() : "";
    char* end = nullptr;
    const unsigned long long seed = std::strtoull(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0') return r.Error(ef + ".seed", "expected a decimal string");
    g.seed = seed;
  }
  if (x.Has("params")) {
    const Value& p = x.Get("params");
    if (!p.IsObject()) return r.Error(ef + ".params", "expected an object");
    for (const std::string& k : p.Keys()) {
      if (!p.Get(k).IsNumber()) return r.Error(ef + ".params." + k, "expected a number");
      g.params[k] = p.Get(k).GetNumberAsDouble();
    }
  }
  VRG_ASSIGN_OR_RETURN(g.layer_gap_m, GetNumber(r, x, "layer_gap_m", ef));
  if (!x.Has("canonical_box") || !x.Get("canonical_box").IsObject()) {
    return r.Error(ef + ".canonical_box", "missing object");
  }
  VRG_ASSIGN_OR_RETURN(const Vec3d lo,
                       GetVec3(r, x.Get("canonical_box"), "min", ef + ".canonical_box"));
  VRG_ASSIGN_OR_RETURN(const Vec3d hi,
                       GetVec3(r, x.Get("canonical_box"), "max", ef + ".canonical_box"));
  g.canonical_box = Box3d(lo, hi);
  if (g.canonical_box.Empty() || !(g.canonical_box.MaxEdge() > 0)) {
    return r.Error(ef + ".canonical_box", "empty box");
  }
  return Status::Ok();
}

// The worn positions (`_WORN`), which a worn-NOCS garment must have and a flat one must not.
Status ReadWornPositions(const Reader& r, const tinygltf::Primitive& prim, const std::string& pf,
                         NocsShape shape, GarmentAsset* out) {
  auto it = prim.attributes.find("_WORN");
  const std::string f = pf + ".attributes._WORN";
  if (shape == NocsShape::kFlat) {
    if (it != prim.attributes.end())
      return r.Error(f, "present in a flat-NOCS garment (format 1, or nocs_shape \"flat\")");
    return Status::Ok();
  }
  if (it == prim.attributes.end()) return r.Error(f, "missing (nocs_shape is \"worn\")");
  VRG_ASSIGN_OR_RETURN(const auto worn,
                       r.Read<float>(it->second, TINYGLTF_COMPONENT_TYPE_FLOAT, 3, f));
  if (worn.size() != 3 * out->rest_positions.size())
    return r.Error(f,
                   "count differs from POSITION's " + std::to_string(out->rest_positions.size()));
  for (size_t i = 0; i < worn.size(); i += 3) {
    const Vec3f p(worn[i], worn[i + 1], worn[i + 2]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return r.Error(f, "vertex " + std::to_string(i / 3) + " is not finite");
    out->worn_positions.push_back(p);
  }
  return Status::Ok();
}

// The per-vertex attributes: positions, NOCS, labels and twins.
Status ReadGarmentVertices(const Reader& r, const tinygltf::Primitive& prim, const std::string& pf,
                           GarmentAsset* out) {
  GarmentAsset& g = *out;
  auto attribute = [&](const char* name) -> int {
    auto it = prim.attributes.find(name);
    return it == prim.attributes.end() ? -1 : it->second;
  };
  for (const char* name : {"POSITION", "_NOCS", "_LABELS", "_TWIN"}) {
    if (attribute(name) < 0) return r.Error(pf + ".attributes." + name, "missing");
  }
  VRG_ASSIGN_OR_RETURN(const auto pos,
                       r.Read<float>(attribute("POSITION"), TINYGLTF_COMPONENT_TYPE_FLOAT, 3,
                                     pf + ".attributes.POSITION"));
  VRG_ASSIGN_OR_RETURN(const auto nocs,
                       r.Read<float>(attribute("_NOCS"), TINYGLTF_COMPONENT_TYPE_FLOAT, 3,
                                     pf + ".attributes._NOCS"));
  VRG_ASSIGN_OR_RETURN(const auto labels,
                       r.Read<uint8_t>(attribute("_LABELS"), TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                       4, pf + ".attributes._LABELS"));
  VRG_ASSIGN_OR_RETURN(const auto twin,
                       r.Read<float>(attribute("_TWIN"), TINYGLTF_COMPONENT_TYPE_FLOAT, 1,
                                     pf + ".attributes._TWIN"));
  const size_t n = pos.size() / 3;
  if (nocs.size() != 3 * n || labels.size() != 4 * n || twin.size() != n) {
    return r.Error(pf + ".attributes",
                   "attribute counts differ from POSITION's " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    g.rest_positions.push_back({pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]});
    g.nocs.push_back({nocs[3 * i], nocs[3 * i + 1], nocs[3 * i + 2]});
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(pos[3 * i + k]))
        return r.Error(pf + ".attributes.POSITION",
                       "vertex " + std::to_string(i) + " is not finite");
      if (!std::isfinite(nocs[3 * i + k]))
        return r.Error(pf + ".attributes._NOCS", "vertex " + std::to_string(i) + " is not finite");
    }
    if (labels[4 * i] >= kNumPanels || labels[4 * i + 1] >= kNumRegions) {
      return r.Error(pf + ".attributes._LABELS",
                     "vertex " + std::to_string(i) + ": panel or region id out of range");
    }
    g.vertex_panel.push_back(static_cast<Panel>(labels[4 * i]));
    g.vertex_region.push_back(static_cast<Region>(labels[4 * i + 1]));
    const float t = twin[i];
    if (!(t == -1.0f || (t >= 0 && t < static_cast<float>(n) && t == std::floor(t)))) {
      return r.Error(pf + ".attributes._TWIN",
                     "vertex " + std::to_string(i) + ": not a vertex index or -1");
    }
    g.twin.push_back(static_cast<int32_t>(t));
  }
  return Status::Ok();
}

// The triangles, every index below the vertex count.
Status ReadGarmentFaces(const Reader& r, const tinygltf::Primitive& prim, const std::string& pf,
                        GarmentAsset* out) {
  GarmentAsset& g = *out;
  const size_t n = g.rest_positions.size();
  if (prim.indices < 0) return r.Error(pf + ".indices", "missing");
  VRG_ASSIGN_OR_RETURN(const auto idx, r.Indices(prim.indices, pf + ".indices"));
  if (idx.size() % 3) return r.Error(pf + ".indices", "count is not a multiple of 3");
  for (size_t i = 0; i < idx.size(); i += 3) {
    for (int k = 0; k < 3; ++k) {
      if (idx[i + k] >= n) {
        return r.Error(pf + ".indices", "index " + std::to_string(idx[i + k]) + " at position " +
                                            std::to_string(i + k) + " exceeds the vertex count");
      }
    }
    g.faces.push_back({static_cast<int32_t>(idx[i]), static_cast<int32_t>(idx[i + 1]),
                       static_cast<int32_t>(idx[i + 2])});
  }
  return Status::Ok();
}

}  // namespace

StatusOr<bool> IsGarmentGlb(const std::string& path) {
  VRG_ASSIGN_OR_RETURN(const tinygltf::Model model, LoadModel(path));
  return !model.meshes.empty() && model.meshes[0].extras.IsObject() &&
         model.meshes[0].extras.Has(kExtrasKey);
}

StatusOr<GarmentAsset> ReadGarmentGlb(const std::string& path) {
  VRG_ASSIGN_OR_RETURN(const tinygltf::Model model, LoadModel(path));
  const Reader r{path, model};
  if (model.meshes.empty()) return r.Error("meshes", "no mesh");
  const tinygltf::Mesh& mesh = model.meshes[0];
  const std::string ef = std::string("meshes[0].extras.") + kExtrasKey;
  if (!mesh.extras.IsObject() || !mesh.extras.Has(kExtrasKey) ||
      !mesh.extras.Get(kExtrasKey).IsObject()) {
    return Status::AtField(StatusCode::kInvalidArgument, path, ef,
                           "missing: not a VR-Garment garment file (use `vrgarment garment "
                           "import` for other meshes)");
  }
  GarmentAsset g;
  int version = 0;
  NocsShape shape = NocsShape::kFlat;  // format 1 has no worn shapes
  VRG_RETURN_IF_ERROR(ReadGarmentExtras(r, mesh.extras.Get(kExtrasKey), ef, &version, &shape, &g));
  if (mesh.primitives.size() != 1) return r.Error("meshes[0].primitives", "expected exactly 1");
  const tinygltf::Primitive& prim = mesh.primitives[0];
  const std::string pf = "meshes[0].primitives[0]";
  VRG_RETURN_IF_ERROR(ReadGarmentVertices(r, prim, pf, &g));
  VRG_RETURN_IF_ERROR(ReadWornPositions(r, prim, pf, shape, &g));
  VRG_RETURN_IF_ERROR(ReadGarmentFaces(r, prim, pf, &g));
  return g;
}

StatusOr<TriangleSoup> LoadGltfTriangles(const std::string& path) {
  VRG_ASSIGN_OR_RETURN(const tinygltf::Model model, LoadModel(path));
  const Reader r{path, model};
  TriangleSoup soup;
  const std::array<double, 16> identity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (scene < static_cast<int>(model.scenes.size())) {
    for (int node : model.scenes[scene].nodes) {
      VRG_RETURN_IF_ERROR(AppendNode(r, node, identity, 0, &soup));
    }
  } else {
    for (size_t i = 0; i < model.meshes.size(); ++i) {
      VRG_RETURN_IF_ERROR(AppendMesh(r, static_cast<int>(i), identity, &soup));
    }
  }
  if (soup.faces.empty()) return Status::DataLoss(path + ": no triangles found");
  return soup;
}

}  // namespace vrg
