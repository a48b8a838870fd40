#include "validation/samples.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "core/random.h"
#include "dataset/numpy_random.h"
#include "dataset/vrfolding_layout.h"
#include "validation/point_grid.h"

namespace vrg {

StatusOr<std::string> ReadWholeArray(const ZarrStore& ds, const std::string& name, int64_t* rows) {
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec s, ds.ReadArraySpec(name));
  size_t bytes = ZarrDtypeSize(s.dtype);
  for (size_t k = 0; k < s.shape.size(); ++k) {
    if (s.chunks[k] != std::max<int64_t>(s.shape[k], 1))
      return Status::AtField(StatusCode::kDataLoss, ds.path() + "/" + name + "/.zarray", "chunks",
                             "expected one chunk holding the whole array");
    bytes *= static_cast<size_t>(s.shape[k]);
  }
  VRG_ASSIGN_OR_RETURN(std::string b,
                       ds.ReadChunk(name, s, std::vector<int64_t>(s.shape.size(), 0)));
  b.resize(bytes);
  if (rows) *rows = s.shape[0];
  return b;
}

StatusOr<double> CanonicalBoxUnionMaxEdge(const ZarrStore& ds, const std::string& category) {
  const std::string name = category + "/" + kCanonicalBoxUnion;
  VRG_ASSIGN_OR_RETURN(const ZarrArraySpec s, ds.ReadArraySpec(name));
  if (s.dtype != ZarrDtype::kF4 || s.shape != std::vector<int64_t>{2, 3})
    return Status::DataLoss(ds.path() + "/" + name + ": expected <f4 (2, 3)");
  VRG_ASSIGN_OR_RETURN(const std::string b, ReadWholeArray(ds, name, nullptr));
  const std::vector<float> box = AsVector<float>(b);
  const double edge = std::max({box[3] - box[0], box[4] - box[1], box[5] - box[2]});
  if (!(edge > 0) || !std::isfinite(edge))
    return Status::DataLoss(ds.path() + "/" + name + ": an empty or non-finite box");
  return edge;
}

std::vector<Vec3f> Halves3(const std::string& b, int64_t rows) {
  std::vector<Vec3f> v(static_cast<size_t>(rows));
  for (int64_t i = 0; i < rows; ++i) {
    uint16_t h[3];
    std::memcpy(h, b.data() + 6 * i, 6);
    v[i] = {HalfToFloat(h[0]), HalfToFloat(h[1]), HalfToFloat(h[2])};
  }
  return v;
}

// Every row count the sample's arrays must share, and every index inside its range.
Status CheckSampleConsistency(const std::string& where, const Sample& s, int64_t n,
                              int64_t rows_nocs, int64_t rows_cls, int64_t rows_rgb, int64_t nv,
                              int64_t rows_mesh_nocs) {
  if (rows_nocs != n || rows_cls != n || rows_rgb != n)
    return Status::DataLoss(where + ": point_cloud arrays differ in length (point " +
                            std::to_string(n) + ", nocs " + std::to_string(rows_nocs) + ", cls " +
                            std::to_string(rows_cls) + ", rgb " + std::to_string(rows_rgb) + ")");
  if (rows_mesh_nocs != nv)
    return Status::DataLoss(where + ": mesh/cloth_nocs_verts has " +
                            std::to_string(rows_mesh_nocs) + " rows for " + std::to_string(nv) +
                            " vertices");
  for (int32_t i : s.faces) {
    if (i < 0 || i >= nv)
      return Status::DataLoss(where + ": mesh/cloth_faces_tri refers to vertex " +
                              std::to_string(i) + " of " + std::to_string(nv));
  }
  for (int32_t i : s.grip_ids) {
    if (i < 0 || i >= nv)
      return Status::DataLoss(where + ": grip_vertex_id holds vertex " + std::to_string(i) +
                              " of " + std::to_string(nv));
  }
  return Status::Ok();
}

StatusOr<Sample> LoadSample(const ZarrStore& ds, const std::string& sg) {
  Sample s;
  int64_t n = 0, n_nocs = 0, n_cls = 0, n_rgb = 0, nv = 0, nv_nocs = 0, nf = 0, k = 0;
  VRG_ASSIGN_OR_RETURN(const std::string pb, ReadSampleArray(ds, sg, SampleArray::kPoint, &n));
  VRG_ASSIGN_OR_RETURN(const std::string nb, ReadSampleArray(ds, sg, SampleArray::kNocs, &n_nocs));
  VRG_ASSIGN_OR_RETURN(const std::string cb, ReadSampleArray(ds, sg, SampleArray::kCls, &n_cls));
  VRG_ASSIGN_OR_RETURN(const std::string rb, ReadSampleArray(ds, sg, SampleArray::kRgb, &n_rgb));
  VRG_ASSIGN_OR_RETURN(const std::string vb,
                       ReadSampleArray(ds, sg, SampleArray::kClothVerts, &nv));
  VRG_ASSIGN_OR_RETURN(const std::string mb,
                       ReadSampleArray(ds, sg, SampleArray::kClothNocsVerts, &nv_nocs));
  VRG_ASSIGN_OR_RETURN(const std::string fb,
                       ReadSampleArray(ds, sg, SampleArray::kClothFaces, &nf));
  s.verts = AsVector<Vec3f>(vb);
  s.mesh_nocs = AsVector<Vec3f>(mb);
  s.faces = AsVector<int32_t>(fb);
  for (const SampleArray grip : {SampleArray::kLeftGrip, SampleArray::kRightGrip}) {
    VRG_ASSIGN_OR_RETURN(const std::string gb, ReadSampleArray(ds, sg, grip, &k));
    const std::vector<int32_t> ids = AsVector<int32_t>(gb);
    if (!ids.empty() && ids[0] != -1) {
      s.grasping = true;
      s.grip_ids.insert(s.grip_ids.end(), ids.begin(), ids.end());
    }
  }
  VRG_RETURN_IF_ERROR(
      CheckSampleConsistency(ds.path() + "/" + sg, s, n, n_nocs, n_cls, n_rgb, nv, nv_nocs));
  const std::vector<Vec3f> pts = Halves3(pb, n), nocs = Halves3(nb, n);
  for (int64_t i = 0; i < n; ++i) {
    if (static_cast<uint8_t>(cb[i]) != 0) continue;
    const Vec3f& p = pts[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return Status::DataLoss(ds.path() + "/" + sg + ": point_cloud/point: garment point " +
                              std::to_string(i) + " is not finite");
    s.points.push_back(pts[i]);
    s.nocs.push_back(nocs[i]);
    s.rgb.push_back({static_cast<uint8_t>(rb[3 * i]), static_cast<uint8_t>(rb[3 * i + 1]),
                     static_cast<uint8_t>(rb[3 * i + 2])});
  }
  return s;
}

Status ProcessPoints(const Sample& s, uint32_t seed, TrackFrame* f, const std::string& where) {
  const int64_t n = static_cast<int64_t>(s.points.size());
  if (n < 8000)
    return Status::InvalidArgument(where + ": " + std::to_string(n) +
                                   " garment points, the loader needs 8000");
  const std::vector<int64_t> perm = NumpyLegacyRandomState(seed).Permutation(n);
  std::vector<int64_t> kept;
  std::unordered_set<uint64_t> seen;
  for (int64_t i = 0; i < 8000; ++i) {
    if (seen.insert(CellKeyOf(s.points[perm[i]], 0.0025)).second) kept.push_back(perm[i]);
  }
  if (kept.size() < 4000)
    return Status::InvalidArgument(where + ": " + std::to_string(kept.size()) +
                                   " voxels, the loader needs 4000");
  const std::vector<int64_t> pick =
      NumpyLegacyRandomState(seed).Permutation(static_cast<int64_t>(kept.size()));
  f->points.resize(4000);
  f->gt_nocs.resize(4000);
  f->rgb.resize(4000);
  for (int i = 0; i < 4000; ++i) {
    f->points[i] = s.points[kept[pick[i]]];
    f->gt_nocs[i] = s.nocs[kept[pick[i]]];
    f->rgb[i] = s.rgb[kept[pick[i]]];
  }
  return Status::Ok();
}

Barycentric SampleSurface(const Sample& s, uint64_t seed, int count) {
  const size_t nt = s.faces.size() / 3;
  std::vector<double> cdf(nt);
  double total = 0;
  for (size_t t = 0; t < nt; ++t) {
    const Vec3d a = ToDouble(s.mesh_nocs[s.faces[3 * t]]),
                b = ToDouble(s.mesh_nocs[s.faces[3 * t + 1]]),
                c = ToDouble(s.mesh_nocs[s.faces[3 * t + 2]]);
    total += Norm(Cross(b - a, c - a));
    cdf[t] = total;
  }
  Rng rng = Rng(seed).Fork(0x73757266ULL);  // "surf"
  Barycentric bc;
  for (int i = 0; i < count; ++i) {
    const double u = rng.Uniform() * total;
    const int32_t t = static_cast<int32_t>(
        std::min<size_t>(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin(), nt - 1));
    double r1 = std::sqrt(rng.Uniform()), r2 = rng.Uniform();
    bc.tri.push_back(t);
    bc.w.push_back({static_cast<float>(1 - r1), static_cast<float>(r1 * (1 - r2)),
                    static_cast<float>(r1 * r2)});
  }
  return bc;
}

std::vector<Vec3f> Interp(const Barycentric& b, const std::vector<Vec3f>& v,
                          const std::vector<int32_t>& faces) {
  std::vector<Vec3f> out(b.tri.size());
  for (size_t i = 0; i < b.tri.size(); ++i) {
    const int32_t t = b.tri[i];
    out[i] = v[faces[3 * t]] * b.w[i].x + v[faces[3 * t + 1]] * b.w[i].y +
             v[faces[3 * t + 2]] * b.w[i].z;
  }
  return out;
}

}  // namespace vrg
