#include "sim/pattern_mesher.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/lloyd_optimize_mesh_2.h>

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

}  // namespace

StatusOr<PatternMesh> MeshPattern(const Outline& outline, const PatternMesherOptions& options) {
  if (outline.size() < 3) return Status::InvalidArgument("outline has fewer than 3 points");
  if (!(options.max_edge_m > 0)) return Status::InvalidArgument("max_edge_m must be > 0");
  const double tolerance = 1e-9;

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
      it = boundary.emplace(v, Classify(outline, {v->point().x(), v->point().y()}, tolerance))
               .first;
    }
    return it->second;
  };

  constexpr int kMaxRounds = 8;
  for (int round = 0;; ++round) {
    CGAL::refine_Delaunay_mesh_2(cdt, criteria);
    if (options.lloyd_iterations > 0) {
      CGAL::lloyd_optimize_mesh_2(cdt,
                                  CGAL::parameters::max_iteration_number = options.lloyd_iterations);
    }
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
      return Status::Internal("pattern mesher: could not remove interior edges between seam "
                              "vertices after " + std::to_string(kMaxRounds) + " rounds");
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
  return mesh;
}

}  // namespace vrg
