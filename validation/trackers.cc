#include <cmath>

#include "validation/mesh_tracker.h"
#include "validation/point_grid.h"
#include "validation/tracker.h"

namespace vrg {
namespace {

class OracleTracker : public Tracker {
 public:
  void Init(const TrackFrame&, const std::vector<Vec3f>&, const std::vector<Vec3f>&) override {}
  TrackPrediction Track(const TrackFrame& next) override { return {next.gt_nocs, next.gt_surface}; }
};

class KnnTracker : public Tracker {
 public:
  void Init(const TrackFrame& first, const std::vector<Vec3f>& first_nocs,
            const std::vector<Vec3f>& query) override {
    prev_points_ = first.points;
    prev_nocs_ = first_nocs;
    query_ = query;
  }
  TrackPrediction Track(const TrackFrame& next) override {
    TrackPrediction p;
    // NOCS propagation: each new point takes its nearest previous point's NOCS.
    const PointGrid prev(prev_points_, 0.01);
    p.nocs.resize(next.points.size());
    for (size_t i = 0; i < next.points.size(); ++i)
      p.nocs[i] = prev_nocs_[prev.Nearest(next.points[i])];
    // The query points: mean task-space position of the 4 points nearest in NOCS.
    const PointGrid nocs(p.nocs, 0.02);
    p.surface.resize(query_.size());
    for (size_t q = 0; q < query_.size(); ++q) {
      int32_t nn[8];
      const int n = nocs.KNearest(query_[q], 4, nn);
      Vec3f s(0, 0, 0);
      for (int k = 0; k < n; ++k) s += next.points[nn[k]];
      p.surface[q] = n > 0 ? s / static_cast<float>(n) : Vec3f(NAN, NAN, NAN);
    }
    prev_points_ = next.points;
    prev_nocs_ = p.nocs;
    return p;
  }

 private:
  std::vector<Vec3f> prev_points_, prev_nocs_, query_;
};

}  // namespace

std::unique_ptr<Tracker> MakeTracker(const std::string& name) {
  if (name == "oracle") return std::make_unique<OracleTracker>();
  if (name == "knn") return std::make_unique<KnnTracker>();
  if (name == "mesh") return MakeMeshTracker();
  return nullptr;
}

}  // namespace vrg
