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
  VRG_ASSIGN_OR_RETURN(std::string b,
                       ds.ReadChunk(name, s, std::vector<int64_t>(s.shape.size(), 0)));
  if (rows) *rows = s.shape[0];
  return b;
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

StatusOr<Sample> LoadSample(const ZarrStore& ds, const std::string& sg) {
  Sample s;
  int64_t n = 0, nv = 0, nf = 0, k = 0;
  VRG_ASSIGN_OR_RETURN(const std::string pb,
                       ReadWholeArray(ds, sg + "/" + SampleArrayName(SampleArray::kPoint), &n));
  VRG_ASSIGN_OR_RETURN(const std::string nb,
                       ReadWholeArray(ds, sg + "/" + SampleArrayName(SampleArray::kNocs), nullptr));
  VRG_ASSIGN_OR_RETURN(const std::string cb,
                       ReadWholeArray(ds, sg + "/" + SampleArrayName(SampleArray::kCls), nullptr));
  VRG_ASSIGN_OR_RETURN(const std::string rb,
                       ReadWholeArray(ds, sg + "/" + SampleArrayName(SampleArray::kRgb), nullptr));
  const std::vector<Vec3f> pts = Halves3(pb, n), nocs = Halves3(nb, n);
  for (int64_t i = 0; i < n; ++i) {
    if (static_cast<uint8_t>(cb[i]) != 0) continue;
    s.points.push_back(pts[i]);
    s.nocs.push_back(nocs[i]);
    s.rgb.push_back({static_cast<uint8_t>(rb[3 * i]), static_cast<uint8_t>(rb[3 * i + 1]),
                     static_cast<uint8_t>(rb[3 * i + 2])});
  }
  VRG_ASSIGN_OR_RETURN(
      const std::string vb,
      ReadWholeArray(ds, sg + "/" + SampleArrayName(SampleArray::kClothVerts), &nv));
  VRG_ASSIGN_OR_RETURN(
      const std::string mb,
      ReadWholeArray(ds, sg + "/" + SampleArrayName(SampleArray::kClothNocsVerts), nullptr));
  VRG_ASSIGN_OR_RETURN(
      const std::string fb,
      ReadWholeArray(ds, sg + "/" + SampleArrayName(SampleArray::kClothFaces), &nf));
  s.verts = AsVector<Vec3f>(vb);
  s.verts.resize(nv);
  s.mesh_nocs = AsVector<Vec3f>(mb);
  s.mesh_nocs.resize(nv);
  s.faces = AsVector<int32_t>(fb);
  s.faces.resize(3 * nf);
  for (const SampleArray grip : {SampleArray::kLeftGrip, SampleArray::kRightGrip}) {
    VRG_ASSIGN_OR_RETURN(const std::string gb,
                         ReadWholeArray(ds, sg + "/" + SampleArrayName(grip), &k));
    std::vector<int32_t> ids = AsVector<int32_t>(gb);
    ids.resize(static_cast<size_t>(k));
    if (!ids.empty() && ids[0] != -1) {
      s.grasping = true;
      s.grip_ids.insert(s.grip_ids.end(), ids.begin(), ids.end());
    }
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
