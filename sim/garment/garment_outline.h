// The flat sewing outline of a procedural garment: one closed polygon in pattern coordinates
// (x, z) = canonical x and z, counter-clockwise, whose edges are labelled as seams (front and back
// are welded there) or openings (neck, hem, cuffs, waist, leg openings, armholes; left open).
// Front and back panels share this outline and its triangulation.
#pragma once

#include <string>
#include <vector>

#include "core/vec.h"
#include "sim/garment/garment_params.h"
#include "sim/model/garment_types.h"

namespace vrg {

enum class EdgeKind : unsigned char { kSeam, kOpening };

struct OutlineSegment {
  std::string name;  // e.g. "hem", "left_side_seam", "neck"
  EdgeKind kind = EdgeKind::kSeam;
};

struct Outline {
  std::vector<Vec2d> points;      // closed polygon, counter-clockwise, no repeated last point
  std::vector<int> edge_segment;  // edge i runs points[i] -> points[(i + 1) % n]
  std::vector<OutlineSegment> segments;

  size_t size() const { return points.size(); }
  EdgeKind EdgeKindOf(size_t edge) const { return segments[edge_segment[edge]].kind; }
  double SignedArea() const;  // > 0 for counter-clockwise
  double Perimeter() const;
  // Distance from p to the nearest seam edge (infinity if there is none).
  double DistanceToSeam(const Vec2d& p) const;
};

// The outline of `category` for `params` (from SampleParams), with edges at most `spacing` long
// (metres); every opening gets at least 4 edges so that it stays open after welding.
Outline BuildOutline(Category category, const GarmentParams& params, double spacing);

// Region of a point of the pattern (which part of the body it covers).
Region RegionAt(Category category, const GarmentParams& params, const Vec2d& xz);

}  // namespace vrg
