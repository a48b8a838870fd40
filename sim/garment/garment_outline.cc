#include "sim/garment/garment_outline.h"

#include <cmath>
#include <limits>

namespace vrg {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr int kMinOpeningEdges = 4;

Vec2d Mirror(const Vec2d& p) { return {-p.x, p.y}; }

// Appends sampled pieces (straight lines, quadratic Beziers, arcs) to an outline, starting at
// `start`. Each piece ends at its end point; the closing piece ends at the start.
class OutlineBuilder {
 public:
  OutlineBuilder(const Vec2d& start, double spacing) : spacing_(spacing) {
    outline_.points.push_back(start);
  }

  void Line(const Vec2d& to, const std::string& name, EdgeKind kind) {
    const Vec2d from = outline_.points.back();
    Curve([&](double t) { return from + (to - from) * t; }, name, kind);
  }
  void Quad(const Vec2d& control, const Vec2d& to, const std::string& name, EdgeKind kind) {
    const Vec2d from = outline_.points.back();
    Curve(
        [&](double t) {
          const double s = 1 - t;
          return from * (s * s) + control * (2 * s * t) + to * (t * t);
        },
        name, kind);
  }
  // Arc of the ellipse centred at `c` with semi-axes (rx, rz), angles a0 -> a1 (radians).
  void Arc(const Vec2d& c, double rx, double rz, double a0, double a1, const std::string& name,
           EdgeKind kind) {
    Curve(
        [&](double t) {
          const double a = a0 + (a1 - a0) * t;
          return Vec2d(c.x + rx * std::cos(a), c.y + rz * std::sin(a));
        },
        name, kind);
  }

  // Removes the duplicated start point the last piece ended on.
  Outline Finish() {
    outline_.points.pop_back();
    return std::move(outline_);
  }

 private:
  template <typename F>
  void Curve(F f, const std::string& name, EdgeKind kind) {
    // Measure the curve finely, then place points at equal arc length.
    constexpr int kFine = 256;
    std::vector<Vec2d> fine(kFine + 1);
    std::vector<double> arc(kFine + 1, 0.0);
    for (int i = 0; i <= kFine; ++i) {
      fine[i] = f(static_cast<double>(i) / kFine);
      if (i) arc[i] = arc[i - 1] + Norm(fine[i] - fine[i - 1]);
    }
    int pieces = std::max(1, static_cast<int>(std::ceil(arc[kFine] / spacing_)));
    if (kind == EdgeKind::kOpening) pieces = std::max(pieces, kMinOpeningEdges);
    const int segment = static_cast<int>(outline_.segments.size());
    outline_.segments.push_back({name, kind});
    int j = 0;
    for (int k = 1; k <= pieces; ++k) {
      Vec2d p = fine[kFine];
      if (k < pieces) {
        const double target = arc[kFine] * k / pieces;
        while (arc[j + 1] < target) ++j;
        const double t = (target - arc[j]) / (arc[j + 1] - arc[j]);
        p = fine[j] + (fine[j + 1] - fine[j]) * t;
      }
      outline_.edge_segment.push_back(segment);
      outline_.points.push_back(p);
    }
  }

  double spacing_;
  Outline outline_;
};

Outline TshirtOutline(const GarmentParams& p, double spacing) {
  const double w = p.at("half_width"), len = p.at("length"), a = p.at("armhole_depth");
  const double ang = p.at("sleeve_angle") * kDegToRad;
  const Vec2d dir(std::cos(ang), -std::sin(ang)), up(std::sin(ang), std::cos(ang));
  const Vec2d hem(p.at("hem_ratio") * w, 0);
  const Vec2d shoulder(w, len - p.at("shoulder_drop"));
  const Vec2d armpit(w, shoulder.y - a);
  const Vec2d cuff_top = shoulder + dir * p.at("sleeve_length");
  const Vec2d cuff_bottom = cuff_top - up * (p.at("cuff_ratio") * a);
  const Vec2d neck(p.at("neck_half_width"), len);
  const double nd = p.at("neck_depth");

  OutlineBuilder b(Mirror(hem), spacing);
  b.Line(hem, "hem", EdgeKind::kOpening);
  b.Line(armpit, "left_side_seam", EdgeKind::kSeam);
  b.Line(cuff_bottom, "left_underarm_seam", EdgeKind::kSeam);
  b.Line(cuff_top, "left_cuff", EdgeKind::kOpening);
  b.Line(shoulder, "left_shoulder_seam", EdgeKind::kSeam);
  b.Line(neck, "left_shoulder_seam", EdgeKind::kSeam);
  b.Arc({0, len}, neck.x, nd, 0, -M_PI, "neck", EdgeKind::kOpening);
  b.Line(Mirror(shoulder), "right_shoulder_seam", EdgeKind::kSeam);
  b.Line(Mirror(cuff_top), "right_shoulder_seam", EdgeKind::kSeam);
  b.Line(Mirror(cuff_bottom), "right_cuff", EdgeKind::kOpening);
  b.Line(Mirror(armpit), "right_underarm_seam", EdgeKind::kSeam);
  b.Line(Mirror(hem), "right_side_seam", EdgeKind::kSeam);
  return b.Finish();
}

Outline TopOutline(const GarmentParams& p, double spacing) {
  const double w = p.at("half_width"), len = p.at("length"), strap = p.at("strap_width");
  const Vec2d hem(p.at("hem_ratio") * w, 0);
  const Vec2d neck(p.at("neck_half_width"), len);
  const Vec2d shoulder(neck.x + strap, len - 0.3 * strap);
  const Vec2d armpit(w, shoulder.y - p.at("armhole_depth"));
  // The armhole scoops inward from the armpit up to the shoulder point.
  const Vec2d control(shoulder.x + 0.15 * (w - shoulder.x),
                      armpit.y + 0.1 * (shoulder.y - armpit.y));
  const double nd = p.at("neck_depth");

  OutlineBuilder b(Mirror(hem), spacing);
  b.Line(hem, "hem", EdgeKind::kOpening);
  b.Line(armpit, "left_side_seam", EdgeKind::kSeam);
  b.Quad(control, shoulder, "left_armhole", EdgeKind::kOpening);
  b.Line(neck, "left_shoulder_seam", EdgeKind::kSeam);
  b.Arc({0, len}, neck.x, nd, 0, -M_PI, "neck", EdgeKind::kOpening);
  b.Line(Mirror(shoulder), "right_shoulder_seam", EdgeKind::kSeam);
  b.Quad(Mirror(control), Mirror(armpit), "right_armhole", EdgeKind::kOpening);
  b.Line(Mirror(hem), "right_side_seam", EdgeKind::kSeam);
  return b.Finish();
}

Outline SkirtOutline(const GarmentParams& p, double spacing) {
  // Flared panel: waist and hem are arcs about the point where the side seams meet, so every
  // corner is a right angle. The hem's lowest point is at z = 0.
  const double f = p.at("flare") * kDegToRad;
  const double r_waist = p.at("waist_half_width") / std::sin(f);
  const double r_hem = r_waist + p.at("length");
  const Vec2d c(0, r_hem);
  const double a_left = -M_PI / 2 + f, a_right = -M_PI / 2 - f;  // +x side, -x side
  const Vec2d waist_left = c + Vec2d(std::cos(a_left), std::sin(a_left)) * r_waist;
  const Vec2d hem_right = c + Vec2d(std::cos(a_right), std::sin(a_right)) * r_hem;

  OutlineBuilder b(hem_right, spacing);
  b.Arc(c, r_hem, r_hem, a_right, a_left, "hem", EdgeKind::kOpening);
  b.Line(waist_left, "left_side_seam", EdgeKind::kSeam);
  b.Arc(c, r_waist, r_waist, a_left, a_right, "waist", EdgeKind::kOpening);
  b.Line(hem_right, "right_side_seam", EdgeKind::kSeam);
  return b.Finish();
}

struct TrousersKeypoints {
  Vec2d waist, hip, outer_hem, inner_hem, crotch;
};

TrousersKeypoints TrousersPoints(const GarmentParams& p) {
  const double ww = p.at("waist_half_width"), len = p.at("length"), rise = p.at("rise");
  const double hw = p.at("hip_ratio") * ww, s = p.at("leg_spread") * kDegToRad;
  const double leg = len - rise;
  const Vec2d centre(hw / 2 + leg * std::sin(s), len - rise - leg * std::cos(s));
  const Vec2d across = Vec2d(std::cos(s), std::sin(s)) * (p.at("hem_ratio") * hw / 2);
  return {{ww, len}, {hw, len - 0.55 * rise}, centre + across, centre - across, {0, len - rise}};
}

Outline TrousersOutline(const GarmentParams& p, double spacing) {
  const TrousersKeypoints k = TrousersPoints(p);
  OutlineBuilder b(k.waist, spacing);
  b.Line(Mirror(k.waist), "waist", EdgeKind::kOpening);
  b.Line(Mirror(k.hip), "right_outseam", EdgeKind::kSeam);
  b.Line(Mirror(k.outer_hem), "right_outseam", EdgeKind::kSeam);
  b.Line(Mirror(k.inner_hem), "right_leg_opening", EdgeKind::kOpening);
  b.Line(k.crotch, "inseam", EdgeKind::kSeam);
  b.Line(k.inner_hem, "inseam", EdgeKind::kSeam);
  b.Line(k.outer_hem, "left_leg_opening", EdgeKind::kOpening);
  b.Line(k.hip, "left_outseam", EdgeKind::kSeam);
  b.Line(k.waist, "left_outseam", EdgeKind::kSeam);
  return b.Finish();
}

}  // namespace

double Outline::SignedArea() const {
  double a = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    a += Cross(points[i], points[(i + 1) % points.size()]);
  }
  return a / 2;
}

double Outline::Perimeter() const {
  double l = 0;
  for (size_t i = 0; i < points.size(); ++i) l += Norm(points[(i + 1) % points.size()] - points[i]);
  return l;
}

double Outline::DistanceToSeam(const Vec2d& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < points.size(); ++i) {
    if (EdgeKindOf(i) != EdgeKind::kSeam) continue;
    best = std::min(best, PointSegmentDistance(p, points[i], points[(i + 1) % points.size()]));
  }
  return best;
}

Outline BuildOutline(Category category, const GarmentParams& params, double spacing) {
  switch (category) {
    case Category::kTshirt:
      return TshirtOutline(params, spacing);
    case Category::kTrousers:
      return TrousersOutline(params, spacing);
    case Category::kTop:
      return TopOutline(params, spacing);
    case Category::kSkirt:
      return SkirtOutline(params, spacing);
  }
  return {};
}

Region RegionAt(Category category, const GarmentParams& params, const Vec2d& xz) {
  switch (category) {
    case Category::kTshirt:
      // Sleeves start at the vertical armhole line x = +-half_width.
      if (xz.x > params.at("half_width")) return Region::kLeftSleeve;
      if (xz.x < -params.at("half_width")) return Region::kRightSleeve;
      return Region::kTorso;
    case Category::kTrousers:
      if (xz.y >= params.at("length") - params.at("rise")) return Region::kPelvis;
      return xz.x > 0 ? Region::kLeftLeg : Region::kRightLeg;
    case Category::kTop:
    case Category::kSkirt:
      return Region::kTorso;
  }
  return Region::kUnknown;
}

}  // namespace vrg
