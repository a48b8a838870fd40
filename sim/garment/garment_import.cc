#include "sim/garment/garment_import.h"

#include <tiny_obj_loader.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>

#include "core/file_util.h"
#include "core/options.h"
#include "sim/garment/canonical_box.h"
#include "sim/garment/garment_gltf.h"
#include "sim/garment/garment_labels.h"
#include "sim/garment/mesh_topology.h"

namespace vrg {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string FormatVec(const Vec3d& v) {
  return "(" + FormatNumber(v.x) + ", " + FormatNumber(v.y) + ", " + FormatNumber(v.z) + ")";
}

// tinyobjloader reads "nan", "abc" and "1e999" as numbers and wraps face indices past 2^31, so
// the numbers of every `v` and `f` line are checked first: vertex coordinates finite decimals,
// face indices non-zero integers that fit (negative ones count back from the last vertex).
Status CheckObjNumbers(const std::string& path, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  for (int64_t n = 1; std::getline(in, line); ++n) {
    std::istringstream tokens(line);
    std::string kind, token;
    tokens >> kind;
    if (kind != "v" && kind != "f") continue;
    auto bad = [&](const std::string& what) {
      return Status::DataLoss(path + ": line " + std::to_string(n) + ": " + what);
    };
    for (int k = 0; tokens >> token; ++k) {
      if (token[0] == '#') break;
      if (kind == "v") {
        if (k >= 3) break;  // optional w or colour
        char* end = nullptr;
        const double x = std::strtod(token.c_str(), &end);
        if (end == token.c_str() || *end != '\0' || !std::isfinite(x))
          return bad("vertex coordinate '" + token.substr(0, 32) + "' is not a finite number");
      } else {
        const std::string index = token.substr(0, token.find('/'));
        char* end = nullptr;
        errno = 0;
        const long long i = std::strtoll(index.c_str(), &end, 10);
        if (end == index.c_str() || *end != '\0' || errno == ERANGE || i == 0 || i > INT32_MAX ||
            i < -static_cast<long long>(INT32_MAX))
          return bad("face index '" + token.substr(0, 32) +
                     "' is not a vertex number (a non-zero integer below 2^31)");
      }
    }
  }
  return Status::Ok();
}

StatusOr<TriangleSoup> LoadObj(const std::string& path) {
  VRG_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  if (text.find('\0') != std::string::npos) {
    return Status::DataLoss(path + ": byte " + std::to_string(text.find('\0')) +
                            ": NUL byte: not a text OBJ file");
  }
  VRG_RETURN_IF_ERROR(CheckObjNumbers(path, text));
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, "", config)) {
    std::string err = reader.Error();
    while (!err.empty() && err.back() == '\n') err.pop_back();
    return Status::DataLoss(path + ": not a readable OBJ file: " + err);
  }
  TriangleSoup soup;
  const auto& v = reader.GetAttrib().vertices;
  for (size_t i = 0; i + 2 < v.size(); i += 3) soup.positions.push_back({v[i], v[i + 1], v[i + 2]});
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const auto& idx = shape.mesh.indices;
    for (size_t i = 0; i + 2 < idx.size(); i += 3) {
      soup.faces.push_back({idx[i].vertex_index, idx[i + 1].vertex_index, idx[i + 2].vertex_index});
    }
  }
  if (soup.faces.empty()) return Status::DataLoss(path + ": no faces found (not an OBJ mesh?)");
  return soup;
}

}  // namespace

Status ImportOptions::Check() const {
  VRG_RETURN_IF_ERROR(CheckOptionRange("ImportOptions.max_vertices", max_vertices, 3, 1000000));
  VRG_RETURN_IF_ERROR(CheckOptionRange("ImportOptions.min_angle_deg", min_angle_deg, 0, 30));
  if (canonical_box) {
    VRG_RETURN_IF_ERROR(CheckOption(!canonical_box->Empty() && canonical_box->MaxEdge() > 0,
                                    "ImportOptions.canonical_box", "must have min < max"));
  }
  return worn.Check();
}

namespace {

bool IsGltfPath(const std::string& path) {
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  return ext == ".glb" || ext == ".gltf";
}

StatusOr<TriangleSoup> LoadTriangles(const std::string& path) {
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  if (ext == ".obj") {
    return LoadObj(path);
  } else if (ext == ".glb" || ext == ".gltf") {
    return LoadGltfTriangles(path);
  } else {
    return Status::InvalidArgument(path + ": unsupported file type '" + ext +
                                   "' (expected .obj, .glb or .gltf)");
  }
}

// Every face index in range, every position finite.
Status CheckSoup(const std::string& path, const TriangleSoup& soup) {
  const int64_t n_in = static_cast<int64_t>(soup.positions.size());
  for (size_t f = 0; f < soup.faces.size(); ++f) {
    for (int32_t i : soup.faces[f]) {
      if (i < 0 || i >= n_in) {
        return Status::DataLoss(path + ": face " + std::to_string(f) + " refers to vertex " +
                                std::to_string(i) + " but the file has " + std::to_string(n_in) +
                                " vertices");
      }
    }
  }
  for (int64_t i = 0; i < n_in; ++i) {
    const Vec3f& p = soup.positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      return Status::DataLoss(path + ": vertex " + std::to_string(i) + " is not finite");
    }
  }
  return Status::Ok();
}

// Welds bit-identical positions (when asked), then drops vertices no face uses: the positions
// left, with the faces renumbered to them; what was removed goes to `note`.
std::vector<Vec3f> WeldAndCompact(const ImportOptions& options,
                                  const std::function<void(const std::string&)>& note,
                                  TriangleSoup* soup_inout) {
  TriangleSoup& soup = *soup_inout;
  const int64_t n_in = static_cast<int64_t>(soup.positions.size());
  std::vector<int32_t> remap(static_cast<size_t>(n_in));
  for (int64_t i = 0; i < n_in; ++i) remap[i] = static_cast<int32_t>(i);
  if (options.weld_duplicates) {
    std::map<std::array<uint32_t, 3>, int32_t> first;
    int64_t welded = 0;
    for (int64_t i = 0; i < n_in; ++i) {
      std::array<uint32_t, 3> key;
      std::memcpy(key.data(), &soup.positions[i], sizeof(key));
      auto [it, inserted] = first.emplace(key, static_cast<int32_t>(i));
      if (!inserted) {
        remap[i] = it->second;
        ++welded;
      }
    }
    if (welded) note("welded " + std::to_string(welded) + " duplicate vertices");
  }
  std::vector<bool> used(static_cast<size_t>(n_in), false);
  for (auto& f : soup.faces) {
    for (int32_t& i : f) {
      i = remap[i];
      used[i] = true;
    }
  }
  std::vector<int32_t> compact(static_cast<size_t>(n_in), -1);
  std::vector<Vec3f> positions;
  for (int64_t i = 0; i < n_in; ++i) {
    if (!used[i]) continue;
    compact[i] = static_cast<int32_t>(positions.size());
    positions.push_back(soup.positions[i]);
  }
  const int64_t unused = n_in - static_cast<int64_t>(positions.size());
  if (unused && options.weld_duplicates) {
    // Welded duplicates are counted above; only report vertices no face referred to.
    int64_t orphans = 0;
    for (int64_t i = 0; i < n_in; ++i) orphans += remap[i] == i && !used[i];
    if (orphans) note("removed " + std::to_string(orphans) + " vertices no face uses");
  } else if (unused) {
    note("removed " + std::to_string(unused) + " vertices no face uses");
  }
  for (auto& f : soup.faces) {
    for (int32_t& i : f) i = compact[i];
  }
  return positions;
}

// What the simulator cannot take: degenerate, non-manifold or inconsistently oriented faces.
Status CheckTopology(const std::string& path, const ImportOptions& options,
                     const MeshReport& report) {
  if (report.repeated_index_faces) {
    return Status::InvalidArgument(
        path + ": degenerate triangle: face " + std::to_string(report.first_repeated_index_face) +
        " uses one vertex twice (" + std::to_string(report.repeated_index_faces) + " such faces)");
  }
  if (report.min_angle_deg < options.min_angle_deg) {
    return Status::InvalidArgument(path + ": degenerate triangle: face " +
                                   std::to_string(report.min_angle_face) + " has an angle of " +
                                   FormatNumber(report.min_angle_deg) + " deg (minimum " +
                                   FormatNumber(options.min_angle_deg) + ")");
  }
  if (report.nonmanifold_edges) {
    return Status::InvalidArgument(path + ": non-manifold mesh: edge (" +
                                   std::to_string(report.first_nonmanifold_edge[0]) + ", " +
                                   std::to_string(report.first_nonmanifold_edge[1]) +
                                   ") is shared by more than two "
                                   "faces (" +
                                   std::to_string(report.nonmanifold_edges) + " such edges)");
  }
  if (report.nonmanifold_vertices) {
    return Status::InvalidArgument(path + ": non-manifold mesh: vertex " +
                                   std::to_string(report.first_nonmanifold_vertex) +
                                   " joins separate fans of faces (" +
                                   std::to_string(report.nonmanifold_vertices) + " such vertices)");
  }
  if (report.inconsistent_edges) {
    return Status::InvalidArgument(path + ": inconsistently oriented faces at edge (" +
                                   std::to_string(report.first_inconsistent_edge[0]) + ", " +
                                   std::to_string(report.first_inconsistent_edge[1]) + ") (" +
                                   std::to_string(report.inconsistent_edges) + " such edges)");
  }
  return Status::Ok();
}

// The asset of `positions` and `faces` in the category's canonical box: the canonical shape (the
// mesh, or its inflation for a flat pattern) and NOCS from the box; labels come after.
StatusOr<GarmentAsset> ImportedAsset(const std::string& path, const ImportOptions& options,
                                     std::vector<Vec3f> positions,
                                     std::vector<std::array<int32_t, 3>> faces) {
  GarmentAsset g;
  g.category = options.category;
  g.source = "imported";
  g.canonical_box = options.canonical_box ? *options.canonical_box : CanonicalBox(options.category);
  if (options.shape == ImportShape::kFlat) {
    StatusOr<std::vector<Vec3f>> worn = MakeWornShape(positions, faces, options.worn);
    if (!worn.ok()) return worn.status().WithContext(path);
    g.worn_positions = std::move(*worn);
  } else {
    g.worn_positions = positions;
  }
  for (size_t i = 0; i < g.worn_positions.size(); ++i) {
    const Vec3d p = ToDouble(g.worn_positions[i]);
    if (!g.canonical_box.Contains(p, 1e-6)) {
      return Status::InvalidArgument(
          path + ": vertex " + std::to_string(i) +
          (options.shape == ImportShape::kFlat ? " worn" : "") + " at " + FormatVec(p) +
          " m lies outside the canonical box " + FormatVec(g.canonical_box.min) + " .. " +
          FormatVec(g.canonical_box.max) +
          " (wrong --up axis, --shape or units? or give a --canonical-box that contains the mesh)");
    }
  }
  g.rest_positions = std::move(positions);
  g.faces = std::move(faces);
  g.nocs = ComputeNocs(g.worn_positions, g.canonical_box);
  for (Vec3f& q : g.nocs) {  // float rounding at the box faces
    for (int k = 0; k < 3; ++k) q[k] = std::min(1.0f, std::max(0.0f, q[k]));
  }
  return g;
}

}  // namespace

StatusOr<GarmentAsset> ImportGarmentMesh(const std::string& path, const ImportOptions& options,
                                         std::vector<std::string>* warnings) {
  VRG_RETURN_IF_ERROR(options.Check());
  VRG_ASSIGN_OR_RETURN(TriangleSoup soup, LoadTriangles(path));
  auto note = [&](const std::string& s) {
    if (warnings) warnings->push_back(path + ": " + s);
  };
  VRG_RETURN_IF_ERROR(CheckSoup(path, soup));
  std::vector<Vec3f> positions = WeldAndCompact(options, note, &soup);
  if (static_cast<int64_t>(positions.size()) > options.max_vertices) {
    return Status::InvalidArgument(
        path + ": " + std::to_string(positions.size()) + " vertices, more than the limit of " +
        std::to_string(options.max_vertices) + " (remesh it, or raise --max-vertices)");
  }
  VRG_RETURN_IF_ERROR(CheckTopology(path, options, AnalyzeMesh(positions, soup.faces)));
  if (options.up.value_or(IsGltfPath(path) ? UpAxis::kY : UpAxis::kZ) == UpAxis::kY) {
    for (Vec3f& p : positions) p = {p.x, -p.z, p.y};
  }
  VRG_ASSIGN_OR_RETURN(GarmentAsset g,
                       ImportedAsset(path, options, std::move(positions), std::move(soup.faces)));
  const LabelInference labels = InferGarmentLabels(&g);
  if (!labels.panels) note("no front/back panels: " + labels.why_not + "; folding will refuse it");
  return g;
}

StatusOr<GarmentAsset> LoadEpisodeGarment(const std::string& path, const ImportOptions& options) {
  if (IsGltfPath(path)) {
    VRG_ASSIGN_OR_RETURN(const bool ours, IsGarmentGlb(path));
    if (ours) {
      VRG_ASSIGN_OR_RETURN(GarmentAsset g, ReadGarmentGlb(path));
      if (g.category != options.category) {
        return Status::InvalidArgument(path + ": a " + CategoryName(g.category) +
                                       " garment, not a " + CategoryName(options.category) +
                                       " (give --category " + CategoryName(g.category) + ")");
      }
      return g;
    }
  }
  return ImportGarmentMesh(path, options);
}

}  // namespace vrg
