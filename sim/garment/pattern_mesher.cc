#include "sim/garment/pattern_mesher.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Random.h>

#include <cmath>
#include <map>

namespace vrg {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<K, Tds>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;
using Point = K::Point_2;

// Boundary classification of a point: the outline edge it lies on (-1 if none) and whether it lies
// on a seam edge.
struct OnOutline {
  int32_t edge = -1;
  bool seam = false;
};

OnOutline Classify(const Outline& outline, const Vec2d& p, double tolerance) {
  OnOutline r;
  const size_t n = outline.size();
  for (size_t i = 0; i < n; ++i) {
    if (PointSegmentDistance(p, outline.points[i], outline.points[(i + 1) % n]) > tolerance) {
      continue;
    }
    if (r.edge < 0) r.edge = static_cast<int32_t>(i);
    if (outline.EdgeKindOf(i) == EdgeKind::kSeam) r.seam = true;
  }
  return r;
}

double MinAngle(const Vec2d& a, const Vec2d& b, const Vec2d& c) {
  // Smallest angle of a counter-clockwise triangle; -1 if it is inverted or degenerate.
  if (Cross(b - a, c - a) <= 0) return -1;
  const Vec2d p[3] = {a, b, c};
  double best = M_PI;
  for (int i = 0; i < 3; ++i) {
    const Vec2d u = p[(i + 1) % 3] - p[i], v = p[(i + 2) % 3] - p[i];
    best = std::min(best, std::atan2(std::abs(Cross(u, v)), Dot(u, v)));
  }
  return best;
}

// Guarded centroidal smoothing: each interior vertex, in index order, moves to the area-weighted
// centroid of its incident triangles if that does not lower the smallest angle among them. The
// topology is fixed, so the guarantees of the refinement (angles, seam edges) are kept. (CGAL's
// Lloyd optimiser was measured to give different meshes for the same input within one process.)
void SmoothPattern(int iterations, PatternMesh* mesh) {
  const size_t n = mesh->vertices.size();
  std::vector<std::vector<int32_t>> incident(n);
  for (size_t f = 0; f < mesh->faces.size(); ++f) {
    for (int32_t v : mesh->faces[f]) incident[v].push_back(static_cast<int32_t>(f));
  }
  std::vector<Vec2d>& x = mesh->vertices;
  auto worst = [&](int32_t v) {
    double m = M_PI;
    for (int32_t f : incident[v]) {
      const auto& t = mesh->faces[f];
      m = std::min(m, MinAngle(x[t[0]], x[t[1]], x[t[2]]));
    }
    return m;
  };
  for (int it = 0; it < iterations; ++it) {
    for (size_t v = 0; v < n; ++v) {
      if (mesh->outline_edge[v] >= 0 || incident[v].empty()) continue;
      Vec2d centroid(0, 0);
      double area = 0;
      for (int32_t f : incident[v]) {
        const auto& t = mesh->faces[f];
        const double a = 0.5 * Cross(x[t[1]] - x[t[0]], x[t[2]] - x[t[0]]);
        centroid = centroid + (x[t[0]] + x[t[1]] + x[t[2]]) * (a / 3);
        area += a;
      }
      if (!(area > 0)) continue;
      const Vec2d old = x[v];
      const double before = worst(static_cast<int32_t>(v));
      x[v] = centroid / area;
      if (worst(static_cast<int32_t>(v)) < before) x[v] = old;
    }
  }
}

}  // namespace

StatusOr<PatternMesh> MeshPattern(const Outline& outline, const PatternMesherOptions& options) {
  if (outline.size() < 3) return Status::InvalidArgument("outline has fewer than 3 points");
  if (!(options.max_edge_m > 0)) return Status::InvalidArgument("max_edge_m must be > 0");
  const double tolerance = 1e-9;
  // Defensive: CGAL components may draw from the process-wide CGAL::get_default_random().
  CGAL::get_default_random() = CGAL::Random(0);

  Cdt cdt;
  std::vector<Cdt::Vertex_handle> handles;
  handles.reserve(outline.size());
  for (const Vec2d& p : outline.points) handles.push_back(cdt.insert(Point(p.x, p.y)));
  for (size_t i = 0; i < handles.size(); ++i) {
    cdt.insert_constraint(handles[i], handles[(i + 1) % handles.size()]);
  }

  const Criteria criteria(options.shape_bound, options.max_edge_m);
  std::map<Cdt::Vertex_handle, OnOutline> boundary;
  auto classify = [&](Cdt::Vertex_handle v) -> const OnOutline& {
    auto it = boundary.find(v);
    if (it == boundary.end()) {
      it =
          boundary.emplace(v, Classify(outline, {v->point().x(), v->point().y()}, tolerance)).first;
    }
    return it->second;
  };

  constexpr int kMaxRounds = 8;
  for (int round = 0;; ++round) {
    CGAL::refine_Delaunay_mesh_2(cdt, criteria);
    boundary.clear();
    // Interior edges (both faces inside) whose two end points are welded seam vertices.
    std::vector<Point> splits;
    for (auto e = cdt.finite_edges_begin(); e != cdt.finite_edges_end(); ++e) {
      const Cdt::Face_handle f = e->first;
      const Cdt::Face_handle g = f->neighbor(e->second);
      if (!f->is_in_domain() || cdt.is_infinite(g) || !g->is_in_domain()) continue;
      const Cdt::Vertex_handle a = f->vertex(Cdt::cw(e->second));
      const Cdt::Vertex_handle b = f->vertex(Cdt::ccw(e->second));
      if (classify(a).seam && classify(b).seam) {
        splits.push_back(CGAL::midpoint(a->point(), b->point()));
      }
    }
    if (splits.empty()) break;
    if (round + 1 == kMaxRounds) {
      return Status::Internal(
          "pattern mesher: could not remove interior edges between seam "
          "vertices after " +
          std::to_string(kMaxRounds) + " rounds");
    }
    for (const Point& p : splits) cdt.insert(p);
  }

  PatternMesh mesh;
  std::map<Cdt::Vertex_handle, int32_t> index;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    // Keep only vertices used by a face inside the domain.
    bool used = false;
    Cdt::Face_circulator fc = cdt.incident_faces(v), done = fc;
    if (fc != nullptr) {
      do {
        used |= !cdt.is_infinite(fc) && fc->is_in_domain();
      } while (++fc != done);
    }
    if (!used) continue;
    index[v] = static_cast<int32_t>(mesh.vertices.size());
    mesh.vertices.push_back({v->point().x(), v->point().y()});
    const OnOutline& on = classify(v);
    mesh.outline_edge.push_back(on.edge);
    mesh.on_seam.push_back(on.seam);
  }
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    mesh.faces.push_back({index.at(f->vertex(0)), index.at(f->vertex(1)), index.at(f->vertex(2))});
  }
  SmoothPattern(options.smoothing_iterations, &mesh);
  return mesh;
}

}  // namespace vrg
