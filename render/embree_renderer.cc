#include "render/embree_renderer.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>

#include "core/cpu_features.h"
#include "core/options.h"
#include "render/pixel_rows.h"
#include "zarr/zarr_store.h"

namespace vrg {

Status RendererOptions::Check() const {
  return CheckOption(threads >= 0 && threads <= 256, "RendererOptions.threads",
                     "must be in [0, 256] (0 = all cores)");
}

namespace {

// Tiles of 64 x 8 pixels: a tile's row of any output is a whole number of 64-byte cache lines
// (depth 256 bytes, NOCS 384 or 768, RGB 192, mask 64), so the staged rows stream out whole.
constexpr int kTileW = 64, kTileH = 8;
constexpr int kBlock = 4;  // 4x4 rays per packet

// Linear [0, 1] -> sRGB u8 through a 4096-entry table (exact and fast).
struct SrgbTable {
  uint8_t v[4097];
  SrgbTable() {
    for (int i = 0; i <= 4096; ++i) {
      const double c = i / 4096.0;
      const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
      v[i] = static_cast<uint8_t>(std::lround(std::clamp(s, 0.0, 1.0) * 255));
    }
  }
  uint8_t operator()(double linear) const {
    return v[static_cast<int>(std::clamp(linear, 0.0, 1.0) * 4096 + 0.5)];
  }
};
const SrgbTable& Srgb() {
  static const SrgbTable t;
  return t;
}

// The hand's spheres: every joint (radius from the input, at least 6 mm so fingers stay visible).
constexpr int kHandSpheres = kNumHandJoints;

}  // namespace

struct EmbreeRenderer::Impl {
  RendererOptions options;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry garment_geom = nullptr;
  std::array<RTCGeometry, 2> hand_geom{};
  unsigned table_id = RTC_INVALID_GEOMETRY_ID, garment_id = RTC_INVALID_GEOMETRY_ID;
  std::array<unsigned, 2> hand_id{RTC_INVALID_GEOMETRY_ID, RTC_INVALID_GEOMETRY_ID};
  std::array<bool, 2> hand_enabled{true, true};
  std::vector<float> garment_vertices;  // 3 N + 1 padding float (Embree's 16-byte loads)
  std::array<std::vector<float>, 2> hand_vertices;  // 4 per sphere (x, y, z, r)
  std::vector<uint32_t> faces;
  std::vector<uint8_t> flat_albedo;  // per face: its three corners have the same front weight
  std::array<Vec3f, 8> table_corners{};
  std::array<std::array<uint32_t, 3>, 12> table_faces{};
  // Per vertex, what shading interpolates: NOCS x, y, z and the front weight of the colour (1 on
  // the front panel, 0 on the back, 0.5 on a seam), 16 bytes each so that one load fetches all.
  struct alignas(16) VertexAttributes {
    float nocs[3];
    float front;
  };
  std::vector<VertexAttributes> attributes;
  std::vector<Vec3f> pattern;  // per vertex: rest (x, z, 0), the texture coordinates (m)
  std::unique_ptr<tbb::task_arena> arena;
  int threads = 1;
  bool f16c = false;  // the CPU converts to half in hardware
  std::string error;  // from the device error callback
  std::mutex error_mu;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  uint8_t Label(unsigned geom) const {
    if (geom == garment_id) return kMaskGarment;
    if (geom == table_id) return kMaskTable;
    if (geom == hand_id[0]) return kMaskLeftHand;
    if (geom == hand_id[1]) return kMaskRightHand;
    return kMaskBackground;
  }

  // Material colours as floats (once per tile, not per pixel).
  struct Palette {
    float front[3] = {}, back[3] = {}, table[3] = {}, hand[3] = {}, background[3] = {};
    uint32_t background_rgb = 0;  // sRGB bytes r | g << 8 | b << 16, bit 24 set
    Palette() = default;
    explicit Palette(const Materials& m) {
      background_rgb = 1u << 24;
      for (int c = 0; c < 3; ++c) {
        front[c] = static_cast<float>(m.garment_front[c]);
        back[c] = static_cast<float>(m.garment_back[c]);
        table[c] = static_cast<float>(m.table[c]);
        hand[c] = static_cast<float>(m.hand[c]);
        background[c] = static_cast<float>(m.background[c]);
        const float linear = std::max(std::min(background[c], 1.f), 0.f);
        background_rgb |= uint32_t{Srgb().v[static_cast<int>(linear * 4096.f + 0.5f)]} << (8 * c);
      }
    }
  };

  // The colour of every pixel of each flat-coloured triangle as seen from `origin` (sRGB bytes
  // r | g << 8 | b << 16, bit 24 set where valid): garment faces, then the table's 12. Flat
  // shading makes a triangle's lighting the same at every pixel (ambient and directional lights
  // do not depend on the position, and the normal faces the camera across the whole triangle),
  // so a face whose corners have the same front weight has one colour. Empty where that does
  // not hold for the view (a texture, point lights or shadows): every pixel is then shaded.
  void FlatColors(const Vec3d& origin, const PreparedLights& lights, const Materials& mat,
                  const Palette& pal, std::vector<uint32_t>* colors) const;

  // What a view's RGB is shaded with, prepared once per view.
  struct ViewShading {
    const PreparedLights* lights = nullptr;
    const Materials* mat = nullptr;
    Palette palette;
    const uint32_t* flat_colors = nullptr;  // FlatColors, or null: every pixel shaded
  };

  // Traces one tile; fills the outputs at its pixels (RGB only with `shading`; only depth_only
  // when that is given: the tracing ceiling).
  void TraceTile(const Camera& cam, int tx, int ty, const ViewShading* shading, ViewImages* out,
                 std::vector<float>* depth_only) const;
  // Fills row r (lanes 4r..4r+3, the first `cols` of them inside the image) of a traced packet
  // into `out` from its pixel px0: depth, mask, NOCS and, with `shading`, RGB. TraceTile passes
  // its per-thread tile buffer, which it then streams to the view's images.
  void ShadeRow(const RTCRayHit16& rh, int r, int cols, size_t px0, const ViewShading* shading,
                const Vec3d& origin, ViewImages* out) const;
  // Create's steps: the device and scene, then the table, the garment and the hands.
  Status CreateDevice();
  void AddTable(const ClothSimOptions& sim);
  Status AddGarment(const GarmentAsset& garment);
  void AddHands();
  // ShadeRow's steps, in order.
  struct RowHits;
  RowHits ClassifyRow(const RTCRayHit16& rh, int r) const;
  void InterpolateGarment(const RTCRayHit16& rh, RowHits* h) const;
  void StoreDepthAndMask(const RTCRayHit16& rh, const RowHits& h, int cols, size_t px0,
                         ViewImages* out) const;
  void StoreNocs(const RowHits& h, int cols, size_t px0, ViewImages* out) const;
  bool StoreFlatRow(const RTCRayHit16& rh, const RowHits& h, int cols, size_t px0,
                    const ViewShading& shading, ViewImages* out) const;
  void RowAlbedo(const RTCRayHit16& rh, const RowHits& h, const ViewShading& shading,
                 float (*alb)[4]) const;
  void DirectLight(const RTCRayHit16& rh, int o, const PreparedLights& lights, float (*normal)[4],
                   float (*light)[4]) const;
  void AddShadowedLights(const RTCRayHit16& rh, const RowHits& h, int cols, const Vec3d& origin,
                         const PreparedLights& lights, const float (*n)[4],
                         float (*light)[4]) const;
  bool Occluded(const Vec3d& from, const Vec3d& dir, double dist) const;
  void StoreSrgbRow(const RowHits& h, const float (*alb)[4], const float (*light)[4], int cols,
                    size_t px0, ViewImages* out) const;
};

EmbreeRenderer::EmbreeRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EmbreeRenderer::~EmbreeRenderer() = default;
int EmbreeRenderer::threads() const { return impl_->threads; }

// The Embree device on `m.threads` threads (errors go to m.error) and an empty dynamic scene.
Status EmbreeRenderer::Impl::CreateDevice() {
  Impl& m = *this;
  const RendererOptions& options = m.options;
  m.threads = options.threads > 0
                  ? options.threads
                  : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  m.arena = std::make_unique<tbb::task_arena>(m.threads);
  m.f16c = CpuHasF16c();
  const std::string config = "threads=" + std::to_string(m.threads) + ",start_threads=1";
  m.device = rtcNewDevice(config.c_str());
  if (!m.device) return Status::Internal("Embree: rtcNewDevice failed");
  rtcSetDeviceErrorFunction(
      m.device,
      [](void* user, RTCError code, const char* str) {
        Impl* self = static_cast<Impl*>(user);
        std::lock_guard<std::mutex> lock(self->error_mu);
        if (self->error.empty())
          self->error = "Embree error " + std::to_string(code) + ": " + (str ? str : "");
      },
      &m);
  m.scene = rtcNewScene(m.device);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_LOW);
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_DYNAMIC | RTC_SCENE_FLAG_ROBUST);
  return Status::Ok();
}

// The table: a box, top at table_top_m, centred on x = z = 0.
void EmbreeRenderer::Impl::AddTable(const ClothSimOptions& sim) {
  Impl& m = *this;
  RTCGeometry t = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  float* v = static_cast<float*>(rtcSetNewGeometryBuffer(t, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float), 8));
  const float hx = static_cast<float>(sim.table_size_x_m / 2),
              hz = static_cast<float>(sim.table_size_z_m / 2);
  const float top = static_cast<float>(sim.table_top_m),
              bottom = static_cast<float>(sim.table_top_m - sim.table_thickness_m);
  for (int i = 0; i < 8; ++i) {
    v[3 * i + 0] = (i & 1) ? hx : -hx;
    v[3 * i + 1] = (i & 2) ? top : bottom;
    v[3 * i + 2] = (i & 4) ? hz : -hz;
  }
  unsigned* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      t, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 12));
  const unsigned quads[6][4] = {{2, 3, 7, 6}, {0, 4, 5, 1}, {0, 1, 3, 2},
                                {4, 6, 7, 5}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (int q = 0; q < 6; ++q) {
    const unsigned* c = quads[q];
    const unsigned tri[6] = {c[0], c[1], c[2], c[0], c[2], c[3]};
    std::copy(tri, tri + 6, idx + 6 * q);
    m.table_faces[2 * q] = {c[0], c[1], c[2]};
    m.table_faces[2 * q + 1] = {c[0], c[2], c[3]};
  }
  for (int i = 0; i < 8; ++i) m.table_corners[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  rtcCommitGeometry(t);
  m.table_id = rtcAttachGeometry(m.scene, t);
  rtcReleaseGeometry(t);
}

// The garment: a vertex buffer shared with SetFrame (refit per frame), its faces, the per-vertex
// attributes that shading interpolates and which faces are flat-coloured.
Status EmbreeRenderer::Impl::AddGarment(const GarmentAsset& garment) {
  Impl& m = *this;
  const size_t n = garment.rest_positions.size();
  if (n == 0 || garment.faces.empty())
    return Status::InvalidArgument("renderer: the garment has no triangles");
  m.garment_vertices.assign(3 * n + 1, 0.f);
  for (const auto& f : garment.faces) {
    for (int k = 0; k < 3; ++k) m.faces.push_back(static_cast<uint32_t>(f[k]));
  }
  if (garment.nocs.size() != n)
    return Status::InvalidArgument("renderer: the garment has no NOCS for every vertex");
  m.attributes.resize(n);
  for (const Vec3f& p : garment.rest_positions) m.pattern.push_back({p.x, p.z, 0});
  for (size_t i = 0; i < n; ++i) {
    const Panel p = i < garment.vertex_panel.size() ? garment.vertex_panel[i] : Panel::kUnknown;
    m.attributes[i] = {{garment.nocs[i].x, garment.nocs[i].y, garment.nocs[i].z},
                       p == Panel::kFront  ? 1.f
                       : p == Panel::kBack ? 0.f
                                           : 0.5f};
  }
  for (size_t f = 0; f < m.faces.size(); f += 3) {
    const float w = m.attributes[m.faces[f]].front;
    m.flat_albedo.push_back(w == m.attributes[m.faces[f + 1]].front &&
                            w == m.attributes[m.faces[f + 2]].front);
  }
  m.garment_geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(m.garment_geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             m.garment_vertices.data(), 0, 3 * sizeof(float), n);
  rtcSetSharedGeometryBuffer(m.garment_geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                             m.faces.data(), 0, 3 * sizeof(uint32_t), garment.faces.size());
  rtcSetGeometryBuildQuality(m.garment_geom, RTC_BUILD_QUALITY_REFIT);
  rtcCommitGeometry(m.garment_geom);
  m.garment_id = rtcAttachGeometry(m.scene, m.garment_geom);
  rtcReleaseGeometry(m.garment_geom);
  return Status::Ok();
}

// Each hand: kHandSpheres spheres whose buffer SetFrame fills.
void EmbreeRenderer::Impl::AddHands() {
  Impl& m = *this;
  for (int h = 0; h < 2; ++h) {
    m.hand_vertices[h].assign(4 * kHandSpheres, 0.f);
    RTCGeometry s = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    rtcSetSharedGeometryBuffer(s, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                               m.hand_vertices[h].data(), 0, 4 * sizeof(float), kHandSpheres);
    rtcSetGeometryBuildQuality(s, RTC_BUILD_QUALITY_REFIT);
    rtcCommitGeometry(s);
    m.hand_geom[h] = s;
    m.hand_id[h] = rtcAttachGeometry(m.scene, s);
    rtcReleaseGeometry(s);
  }
}

StatusOr<std::unique_ptr<EmbreeRenderer>> EmbreeRenderer::Create(const GarmentAsset& garment,
                                                                 const ClothSimOptions& sim,
                                                                 const RendererOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  VRG_RETURN_IF_ERROR(impl->CreateDevice());
  if (options.table) impl->AddTable(sim);
  VRG_RETURN_IF_ERROR(impl->AddGarment(garment));
  if (options.hands) impl->AddHands();
  {
    std::lock_guard<std::mutex> lock(impl->error_mu);
    if (!impl->error.empty()) return Status::Internal(impl->error);
  }
  return std::unique_ptr<EmbreeRenderer>(new EmbreeRenderer(std::move(impl)));
}

Status EmbreeRenderer::SetFrame(const std::vector<Vec3f>& garment_world,
                                const std::array<HandInput, 2>& hands) {
  Impl& m = *impl_;
  const size_t n = m.attributes.size();
  if (garment_world.size() != n) {
    return Status::InvalidArgument("renderer: frame has " + std::to_string(garment_world.size()) +
                                   " vertices, the garment " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    m.garment_vertices[3 * i + 0] = garment_world[i].x;
    m.garment_vertices[3 * i + 1] = garment_world[i].y;
    m.garment_vertices[3 * i + 2] = garment_world[i].z;
  }
  rtcUpdateGeometryBuffer(m.garment_geom, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(m.garment_geom);
  if (m.options.hands) {
    for (int h = 0; h < 2; ++h) {
      const HandInput& in = hands[h];
      const bool active = in.active;
      if (active != m.hand_enabled[h]) {
        if (active)
          rtcEnableGeometry(m.hand_geom[h]);
        else
          rtcDisableGeometry(m.hand_geom[h]);
        m.hand_enabled[h] = active;
      }
      if (!active) continue;
      float* v = m.hand_vertices[h].data();
      for (int j = 0; j < kHandSpheres; ++j) {
        const HandJointPose& jp = in.joints[j];
        const Vec3d p =
            jp.position_valid ? jp.world_from_joint.translation : in.world_from_wrist.translation;
        v[4 * j + 0] = static_cast<float>(p.x);
        v[4 * j + 1] = static_cast<float>(p.y);
        v[4 * j + 2] = static_cast<float>(p.z);
        v[4 * j + 3] = jp.position_valid ? static_cast<float>(std::max(jp.radius_m, 0.006)) : 1e-6f;
      }
      rtcUpdateGeometryBuffer(m.hand_geom[h], RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(m.hand_geom[h]);
    }
  }
  rtcCommitScene(m.scene);
  std::lock_guard<std::mutex> lock(m.error_mu);
  if (!m.error.empty()) return Status::Internal(m.error);
  return Status::Ok();
}

void EmbreeRenderer::Impl::TraceTile(const Camera& cam, int tx, int ty, const ViewShading* shading,
                                     ViewImages* out, std::vector<float>* depth_only) const {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  const Vec3d origin = cam.CenterInWorld();
  const Quatd world_from_cam = cam.cam_from_world.rotation.Conjugate();
  const Vec3d ex = world_from_cam.Rotate({1 / cam.fx, 0, 0});
  const Vec3d ey = world_from_cam.Rotate({0, 1 / cam.fy, 0});
  const Vec3d ez = world_from_cam.Rotate({-cam.cx / cam.fx, -cam.cy / cam.fy, 1});
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const int W = cam.width, H = cam.height;
  // The packet's fields that Embree does not write are set once per tile; per packet only the
  // directions, tfar and the hit's geometry id (left alone on a miss) are.
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int k = 0; k < 16; ++k) {
    rh.ray.org_x[k] = static_cast<float>(origin.x);
    rh.ray.org_y[k] = static_cast<float>(origin.y);
    rh.ray.org_z[k] = static_cast<float>(origin.z);
    rh.ray.tnear[k] = static_cast<float>(cam.near_m);
    rh.ray.time[k] = 0;
    rh.ray.mask[k] = 0xFFFFFFFFu;
    rh.ray.id[k] = static_cast<unsigned>(k);
    rh.ray.flags[k] = 0;
    rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  const float far = static_cast<float>(cam.far_m);
  // The outputs are shaded into a per-thread tile buffer, then streamed to the images.
  thread_local ViewImages stage;
  if (out) stage.Resize(kTileW, kTileH, options.half_nocs);
  for (int by = ty; by < std::min(ty + kTileH, H); by += kBlock) {
    for (int bx = tx; bx < std::min(tx + kTileW, W); bx += kBlock) {
      for (int k = 0; k < 16; ++k) {
        const int u = bx + (k & 3), v = by + (k >> 2);
        valid[k] = (u < W && v < H) ? -1 : 0;
        const Vec3d d = ex * u + ey * v + ez;  // camera-frame z = 1: t is z-depth
        rh.ray.dir_x[k] = static_cast<float>(d.x);
        rh.ray.dir_y[k] = static_cast<float>(d.y);
        rh.ray.dir_z[k] = static_cast<float>(d.z);
        rh.ray.tfar[k] = far;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &ctx, &rh);
      // The packet's 4 rows are 4 consecutive pixels each: 4 SSE lanes, one row at a time.
      for (int r = 0; r < kBlock && by + r < H; ++r) {
        const int cols = std::min(kBlock, W - bx);
        const size_t px0 = static_cast<size_t>(by + r) * W + bx;
        if (depth_only) {
          const __m128i geom = _mm_load_si128(reinterpret_cast<const __m128i*>(rh.hit.geomID) + r);
          const __m128 hit = _mm_castsi128_ps(
              _mm_xor_si128(_mm_cmpeq_epi32(geom, _mm_set1_epi32(-1)), _mm_set1_epi32(-1)));
          StoreRow(depth_only->data() + px0, _mm_and_ps(hit, _mm_load_ps(rh.ray.tfar + 4 * r)),
                   cols);
          continue;
        }
        ShadeRow(rh, r, cols, static_cast<size_t>(by - ty + r) * kTileW + (bx - tx), shading,
                 origin, &stage);
      }
    }
  }
  if (!out) return;
  const size_t n = static_cast<size_t>(std::min(kTileW, W - tx));
  const bool half = options.half_nocs;
  for (int y = ty; y < std::min(ty + kTileH, H); ++y) {
    const size_t src = static_cast<size_t>(y - ty) * kTileW, dst = static_cast<size_t>(y) * W + tx;
    StreamBytes(&out->depth[dst], &stage.depth[src], 4 * n);
    StreamBytes(&out->mask[dst], &stage.mask[src], n);
    if (half) {
      StreamBytes(&out->nocs_half[3 * dst], &stage.nocs_half[3 * src], 6 * n);
    } else {
      StreamBytes(&out->nocs[3 * dst], &stage.nocs[3 * src], 12 * n);
    }
    if (shading) StreamBytes(&out->rgb[3 * dst], &stage.rgb[3 * src], 3 * n);
  }
  _mm_sfence();  // the streamed lines are visible before the tile counts as done
}

// Which lanes of a packet row hit what, and the garment lanes' interpolated attributes.
struct EmbreeRenderer::Impl::RowHits {
  int o = 0;  // first lane of the row
  __m128i hit_i, garment_i, table_i, left_i, right_i;
  __m128 hit, garment;
  int garment_bits = 0;
  // NOCS x, y, z and the colour's front weight, interpolated on garment lanes (0 elsewhere).
  __m128 attr[4];
};

inline EmbreeRenderer::Impl::RowHits EmbreeRenderer::Impl::ClassifyRow(const RTCRayHit16& rh,
                                                                       int r) const {
  RowHits h;
  h.o = 4 * r;
  const int o = h.o;
  const __m128i all = _mm_set1_epi32(-1);
  const __m128i geom = _mm_load_si128(reinterpret_cast<const __m128i*>(rh.hit.geomID + o));
  h.hit_i = _mm_xor_si128(_mm_cmpeq_epi32(geom, all), all);
  h.hit = _mm_castsi128_ps(h.hit_i);
  auto is = [&](unsigned id) {
    return _mm_and_si128(h.hit_i, _mm_cmpeq_epi32(geom, _mm_set1_epi32(static_cast<int>(id))));
  };
  h.garment_i = is(garment_id), h.table_i = is(table_id);
  h.left_i = is(hand_id[0]), h.right_i = is(hand_id[1]);
  h.garment = _mm_castsi128_ps(h.garment_i);
  h.garment_bits = _mm_movemask_ps(h.garment);
  InterpolateGarment(rh, &h);
  return h;
}

inline void EmbreeRenderer::Impl::StoreDepthAndMask(const RTCRayHit16& rh, const RowHits& h,
                                                    int cols, size_t px0, ViewImages* out) const {
  // Depth: z-distance where something is hit, 0 elsewhere.
  StoreRow(out->depth.data() + px0, _mm_and_ps(h.hit, _mm_load_ps(rh.ray.tfar + h.o)), cols);
  // Mask: the labels are 1..4, so the lanes' low bytes packed are the 4 mask bytes.
  const __m128i label =
      _mm_or_si128(_mm_or_si128(_mm_and_si128(h.garment_i, _mm_set1_epi32(kMaskGarment)),
                                _mm_and_si128(h.table_i, _mm_set1_epi32(kMaskTable))),
                   _mm_or_si128(_mm_and_si128(h.left_i, _mm_set1_epi32(kMaskLeftHand)),
                                _mm_and_si128(h.right_i, _mm_set1_epi32(kMaskRightHand))));
  const __m128i label16 = _mm_packs_epi32(label, label);
  const int32_t label_bytes = _mm_cvtsi128_si32(_mm_packus_epi16(label16, label16));
  StoreBytes(out->mask.data() + px0, reinterpret_cast<const uint8_t*>(&label_bytes), 1, cols);
}

// Garment lanes: each corner's attributes are one 16-byte load per lane, transposed to structure
// of arrays (lanes off the garment read triangle 0 and are masked), then interpolated as
// c0 * w + c1 * u + c2 * v.
inline void EmbreeRenderer::Impl::InterpolateGarment(const RTCRayHit16& rh, RowHits* h) const {
  const int o = h->o;
  const __m128 bu = _mm_load_ps(rh.hit.u + o), bv = _mm_load_ps(rh.hit.v + o);
  const __m128 bw = _mm_sub_ps(_mm_sub_ps(_mm_set1_ps(1.f), bu), bv);
  for (__m128& a : h->attr) a = _mm_setzero_ps();
  if (!h->garment_bits) return;
  const uint32_t* f[4];
  for (int k = 0; k < 4; ++k)
    f[k] = &faces[(h->garment_bits >> k & 1) ? 3 * static_cast<size_t>(rh.hit.primID[o + k]) : 0];
  const __m128 weight[3] = {bw, bu, bv};
  for (int j = 0; j < 3; ++j) {
    __m128 a0 = _mm_load_ps(attributes[f[0][j]].nocs), a1 = _mm_load_ps(attributes[f[1][j]].nocs),
           a2 = _mm_load_ps(attributes[f[2][j]].nocs), a3 = _mm_load_ps(attributes[f[3][j]].nocs);
    _MM_TRANSPOSE4_PS(a0, a1, a2, a3);  // now x, y, z, front over the 4 lanes
    const __m128 c[4] = {a0, a1, a2, a3};
    for (int q = 0; q < 4; ++q) {
      const __m128 t = _mm_mul_ps(c[q], weight[j]);
      h->attr[q] = j == 0 ? t : _mm_add_ps(h->attr[q], t);
    }
  }
}

inline void EmbreeRenderer::Impl::StoreNocs(const RowHits& h, int cols, size_t px0,
                                            ViewImages* out) const {
  const __m128 nan = _mm_set1_ps(std::numeric_limits<float>::quiet_NaN());
  const __m128 nocs_x = Select(h.garment, h.attr[0], nan),
               nocs_y = Select(h.garment, h.attr[1], nan),
               nocs_z = Select(h.garment, h.attr[2], nan);
  if (options.half_nocs) {
    StoreHalfRow3(out->nocs_half.data() + 3 * px0, nocs_x, nocs_y, nocs_z, cols, f16c);
  } else {
    StoreRow3(out->nocs.data() + 3 * px0, nocs_x, nocs_y, nocs_z, cols);
  }
}

// Rows whose pixels all lie on flat-coloured triangles or the background take their colour from
// the view's table; false (nothing stored) when a pixel must be shaded.
inline bool EmbreeRenderer::Impl::StoreFlatRow(const RTCRayHit16& rh, const RowHits& h, int cols,
                                               size_t px0, const ViewShading& shading,
                                               ViewImages* out) const {
  uint32_t rgb[4];
  const int background = 0xF ^ _mm_movemask_ps(h.hit);  // lanes that hit nothing
  for (int k = 0; k < 4; ++k) {
    if (background >> k & 1) {
      rgb[k] = shading.palette.background_rgb;
      continue;
    }
    const unsigned id = rh.hit.geomID[h.o + k];
    const size_t prim = rh.hit.primID[h.o + k];
    rgb[k] = id == garment_id ? shading.flat_colors[prim]
             : id == table_id ? shading.flat_colors[flat_albedo.size() + prim]
                              : 0;
    if (!(rgb[k] >> 24)) return false;
  }
  StorePackedRgbRow(out->rgb.data() + 3 * px0, rgb, cols);
  return true;
}

// Albedo by label; the garment's is its front colour times the front weight plus the back colour
// times the rest (a seam vertex is half each), or its texture.
inline void EmbreeRenderer::Impl::RowAlbedo(const RTCRayHit16& rh, const RowHits& h,
                                            const ViewShading& shading, float (*alb)[4]) const {
  const Palette& pal = shading.palette;
  const __m128 wf = h.attr[3], wb = _mm_sub_ps(_mm_set1_ps(1.f), wf);
  const __m128 hand_m = _mm_castsi128_ps(_mm_or_si128(h.left_i, h.right_i));
  const __m128 table_m = _mm_castsi128_ps(h.table_i);
  for (int ch = 0; ch < 3; ++ch) {
    const __m128 front = _mm_set1_ps(pal.front[ch]), back = _mm_set1_ps(pal.back[ch]);
    __m128 a = _mm_set1_ps(pal.background[ch]);
    a = Select(table_m, _mm_set1_ps(pal.table[ch]), a);
    a = Select(hand_m, _mm_set1_ps(pal.hand[ch]), a);
    a = Select(h.garment, _mm_add_ps(_mm_mul_ps(front, wf), _mm_mul_ps(back, wb)), a);
    _mm_store_ps(alb[ch], a);
  }
  const Materials* mat = shading.mat;
  if (!mat->garment_texture || !h.garment_bits) return;
  // Texture lookups per garment lane (pattern-plane coordinates: u along canonical x, v down
  // from canonical z).
  for (int k = 0; k < 4; ++k) {
    if (!(h.garment_bits >> k & 1)) continue;
    const uint32_t* f = &faces[3 * rh.hit.primID[h.o + k]];
    const float u = rh.hit.u[h.o + k], v = rh.hit.v[h.o + k], w = 1.f - u - v;
    const Vec3f q = pattern[f[0]] * w + pattern[f[1]] * u + pattern[f[2]] * v;
    const Vec3f tex = ToFloat(
        mat->garment_texture->Sample(q.x / mat->texture_scale_m, -q.y / mat->texture_scale_m));
    for (int ch = 0; ch < 3; ++ch) {
      const float t = ch == 0 ? tex.x : ch == 1 ? tex.y : tex.z;
      alb[ch][k] = mat->texture_tint ? alb[ch][k] * t : t;
    }
  }
}

// Two-sided Lambert from the ambient and directional lights: the geometric normal turned towards
// the camera goes to `normal`, the light per channel and lane to `light`.
inline void EmbreeRenderer::Impl::DirectLight(const RTCRayHit16& rh, int o,
                                              const PreparedLights& lights, float (*normal)[4],
                                              float (*light)[4]) const {
  const __m128 gx = _mm_load_ps(rh.hit.Ng_x + o), gy = _mm_load_ps(rh.hit.Ng_y + o),
               gz = _mm_load_ps(rh.hit.Ng_z + o);
  const __m128 len2 =
      _mm_add_ps(_mm_add_ps(_mm_mul_ps(gx, gx), _mm_mul_ps(gy, gy)), _mm_mul_ps(gz, gz));
  const __m128 inv = _mm_and_ps(_mm_cmpgt_ps(len2, _mm_setzero_ps()),
                                _mm_div_ps(_mm_set1_ps(1.f), _mm_sqrt_ps(len2)));
  const __m128 facing = _mm_add_ps(_mm_add_ps(_mm_mul_ps(gx, _mm_load_ps(rh.ray.dir_x + o)),
                                              _mm_mul_ps(gy, _mm_load_ps(rh.ray.dir_y + o))),
                                   _mm_mul_ps(gz, _mm_load_ps(rh.ray.dir_z + o)));
  const __m128 s =
      _mm_xor_ps(inv, _mm_and_ps(_mm_cmpgt_ps(facing, _mm_setzero_ps()), _mm_set1_ps(-0.f)));
  const __m128 nx = _mm_mul_ps(gx, s), ny = _mm_mul_ps(gy, s), nz = _mm_mul_ps(gz, s);
  __m128 lr = _mm_set1_ps(lights.ambient[0]), lg = _mm_set1_ps(lights.ambient[1]),
         lb = _mm_set1_ps(lights.ambient[2]);
  for (const PreparedLights::Directional& l : lights.directional) {
    __m128 lam = _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, _mm_set1_ps(l.to_light[0])),
                                       _mm_mul_ps(ny, _mm_set1_ps(l.to_light[1]))),
                            _mm_mul_ps(nz, _mm_set1_ps(l.to_light[2])));
    lam = _mm_max_ps(lam, _mm_setzero_ps());
    lr = _mm_add_ps(lr, _mm_mul_ps(lam, _mm_set1_ps(l.color[0])));
    lg = _mm_add_ps(lg, _mm_mul_ps(lam, _mm_set1_ps(l.color[1])));
    lb = _mm_add_ps(lb, _mm_mul_ps(lam, _mm_set1_ps(l.color[2])));
  }
  _mm_store_ps(light[0], lr), _mm_store_ps(light[1], lg), _mm_store_ps(light[2], lb);
  _mm_store_ps(normal[0], nx), _mm_store_ps(normal[1], ny), _mm_store_ps(normal[2], nz);
}

// Point lights and shadow casters, per hit lane, added to `light`.
inline void EmbreeRenderer::Impl::AddShadowedLights(const RTCRayHit16& rh, const RowHits& h,
                                                    int cols, const Vec3d& origin,
                                                    const PreparedLights& lights,
                                                    const float (*n)[4], float (*light)[4]) const {
  const int hit_bits = _mm_movemask_ps(h.hit);
  const int o = h.o;
  for (int k = 0; k < cols; ++k) {
    if (!(hit_bits >> k & 1)) continue;
    const Vec3d dir(rh.ray.dir_x[o + k], rh.ray.dir_y[o + k], rh.ray.dir_z[o + k]);
    const Vec3d nrm(n[0][k], n[1][k], n[2][k]);
    const Vec3d p = origin + dir * static_cast<double>(rh.ray.tfar[o + k]);
    for (const PreparedLights::Shadowed& l : lights.shadowed) {
      Vec3d to_light = l.direction;
      double dist = std::numeric_limits<double>::infinity(), falloff = 1;
      if (l.point) {
        to_light = l.position - p;
        dist = Norm(to_light);
        to_light = to_light / std::max(dist, 1e-9);
        falloff = 1 / std::max(dist * dist, 1e-4);  // intensity is given at 1 m
      }
      const double lambert = Dot(nrm, to_light);
      if (lambert <= 0) continue;
      if (l.cast_shadows && options.shadows && Occluded(p + nrm * 1e-4, to_light, dist)) continue;
      const double w = lambert * falloff;
      light[0][k] += static_cast<float>(w * l.color.x);
      light[1][k] += static_cast<float>(w * l.color.y);
      light[2][k] += static_cast<float>(w * l.color.z);
    }
  }
}

// Whether anything lies between `from` and `dist` along `dir` (infinite: anything at all).
bool EmbreeRenderer::Impl::Occluded(const Vec3d& from, const Vec3d& dir, double dist) const {
  RTCRay shadow;
  shadow.org_x = static_cast<float>(from.x);
  shadow.org_y = static_cast<float>(from.y);
  shadow.org_z = static_cast<float>(from.z);
  shadow.dir_x = static_cast<float>(dir.x);
  shadow.dir_y = static_cast<float>(dir.y);
  shadow.dir_z = static_cast<float>(dir.z);
  shadow.tnear = 0;
  shadow.tfar = std::isfinite(dist) ? static_cast<float>(dist) : 1e30f;
  shadow.time = 0;
  shadow.mask = 0xFFFFFFFFu;
  shadow.id = 0;
  shadow.flags = 0;
  RTCIntersectContext sctx;
  rtcInitIntersectContext(&sctx);
  rtcOccluded1(scene, &sctx, &shadow);
  return shadow.tfar < 0;
}

// Hit pixels get albedo x light; the background keeps its colour.
inline void EmbreeRenderer::Impl::StoreSrgbRow(const RowHits& h, const float (*alb)[4],
                                               const float (*light)[4], int cols, size_t px0,
                                               ViewImages* out) const {
  const SrgbTable& srgb = Srgb();
  const __m128 lit = _mm_and_ps(h.hit, _mm_set1_ps(1.f));
  const __m128 unlit = _mm_sub_ps(_mm_set1_ps(1.f), lit);
  alignas(16) int32_t index[3][4];  // into the sRGB table: clamp(linear, 0, 1) * 4096, rounded
  for (int ch = 0; ch < 3; ++ch) {
    const __m128 linear = _mm_mul_ps(_mm_load_ps(alb[ch]),
                                     _mm_add_ps(_mm_mul_ps(lit, _mm_load_ps(light[ch])), unlit));
    const __m128 clamped = _mm_max_ps(_mm_min_ps(linear, _mm_set1_ps(1.f)), _mm_setzero_ps());
    _mm_store_si128(
        reinterpret_cast<__m128i*>(index[ch]),
        _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(clamped, _mm_set1_ps(4096.f)), _mm_set1_ps(0.5f))));
  }
  uint8_t* dst = out->rgb.data() + 3 * px0;
  for (int k = 0; k < cols; ++k) {
    for (int ch = 0; ch < 3; ++ch) dst[3 * k + ch] = srgb.v[index[ch][k]];
  }
}

void EmbreeRenderer::Impl::ShadeRow(const RTCRayHit16& rh, int r, int cols, size_t px0,
                                    const ViewShading* shading, const Vec3d& origin,
                                    ViewImages* out) const {
  const RowHits h = ClassifyRow(rh, r);
  StoreDepthAndMask(rh, h, cols, px0, out);
  StoreNocs(h, cols, px0, out);
  if (!shading) return;
  if (shading->flat_colors && StoreFlatRow(rh, h, cols, px0, *shading, out)) return;
  alignas(16) float alb[3][4], normal[3][4], light[3][4];
  RowAlbedo(rh, h, *shading, alb);
  DirectLight(rh, h.o, *shading->lights, normal, light);
  if (!shading->lights->shadowed.empty() && _mm_movemask_ps(h.hit)) {
    AddShadowedLights(rh, h, cols, origin, *shading->lights, normal, light);
  }
  StoreSrgbRow(h, alb, light, cols, px0, out);
}

EmbreeRenderer::PreparedLights EmbreeRenderer::PrepareLights(const std::vector<Light>& lights) {
  PreparedLights p;
  for (const Light& l : lights) {
    const Vec3d col = l.color * l.intensity;
    if (l.type == LightType::kAmbient) {
      p.ambient[0] += static_cast<float>(col.x);
      p.ambient[1] += static_cast<float>(col.y);
      p.ambient[2] += static_cast<float>(col.z);
    } else if (l.type == LightType::kDirectional && !l.cast_shadows) {
      PreparedLights::Directional d;
      const Vec3d t = -l.direction;
      d.to_light[0] = static_cast<float>(t.x), d.to_light[1] = static_cast<float>(t.y),
      d.to_light[2] = static_cast<float>(t.z);
      d.color[0] = static_cast<float>(col.x), d.color[1] = static_cast<float>(col.y),
      d.color[2] = static_cast<float>(col.z);
      p.directional.push_back(d);
    } else {
      PreparedLights::Shadowed s;
      s.point = l.type == LightType::kPoint;
      s.direction = -l.direction;
      s.position = l.position;
      s.color = col;
      s.cast_shadows = l.cast_shadows;
      p.shadowed.push_back(s);
      if (s.point)
        p.point.push_back(0);
      else
        p.shadowed_directional = true;
    }
  }
  return p;
}

void EmbreeRenderer::ForEachTile(const Camera& camera,
                                 const std::function<void(int, int)>& fn) const {
  const int tiles_x = (camera.width + kTileW - 1) / kTileW;
  const int tiles_y = (camera.height + kTileH - 1) / kTileH;
  impl_->arena->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y),
                      [&](const tbb::blocked_range<int>& r) {
                        for (int t = r.begin(); t != r.end(); ++t) {
                          fn((t % tiles_x) * kTileW, (t / tiles_x) * kTileH);
                        }
                      });
  });
}

void EmbreeRenderer::Impl::FlatColors(const Vec3d& origin, const PreparedLights& lights,
                                      const Materials& mat, const Palette& pal,
                                      std::vector<uint32_t>* colors) const {
  colors->clear();
  if (!options.rgb || mat.garment_texture || !lights.shadowed.empty()) return;
  const SrgbTable& srgb = Srgb();
  const Vec3f eye = ToFloat(origin);
  // As ShadeRow per pixel: two-sided Lambert with the normal turned towards the camera, then
  // the sRGB table at clamp(linear, 0, 1) * 4096 + 0.5.
  auto color = [&](const Vec3f& a, const Vec3f& b, const Vec3f& c, const float albedo[3]) {
    const Vec3f e1 = b - a, e2 = c - a;
    const Vec3f g(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x);
    const float len2 = g.x * g.x + g.y * g.y + g.z * g.z;
    const float inv = len2 > 0 ? 1.f / std::sqrt(len2) : 0.f;
    const Vec3f to_face = a - eye;
    const float facing = g.x * to_face.x + g.y * to_face.y + g.z * to_face.z;
    const float s = facing > 0 ? -inv : inv;
    const float nx = g.x * s, ny = g.y * s, nz = g.z * s;
    float light[3] = {lights.ambient[0], lights.ambient[1], lights.ambient[2]};
    for (const PreparedLights::Directional& l : lights.directional) {
      float lam = nx * l.to_light[0] + ny * l.to_light[1] + nz * l.to_light[2];
      lam = lam > 0 ? lam : 0;
      for (int ch = 0; ch < 3; ++ch) light[ch] += lam * l.color[ch];
    }
    uint32_t rgb = 1u << 24;
    for (int ch = 0; ch < 3; ++ch) {
      const float linear = std::max(std::min(albedo[ch] * light[ch], 1.f), 0.f);
      rgb |= uint32_t{srgb.v[static_cast<int>(linear * 4096.f + 0.5f)]} << (8 * ch);
    }
    return rgb;
  };
  const size_t F = flat_albedo.size();
  colors->assign(F + table_faces.size(), 0);
  const float* x = garment_vertices.data();
  // Faces in parallel (each colour depends on its face alone): on one core this table held the
  // other one idle for ~0.07 ms per view.
  arena->execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, F, 512), [&](const tbb::blocked_range<size_t>& r) {
          for (size_t f = r.begin(); f != r.end(); ++f) {
            if (!flat_albedo[f]) continue;
            const uint32_t* c = &faces[3 * f];
            const float w = attributes[c[0]].front;
            float albedo[3];
            for (int ch = 0; ch < 3; ++ch)
              albedo[ch] = pal.front[ch] * w + pal.back[ch] * (1.f - w);
            (*colors)[f] = color(Vec3f(x[3 * c[0]], x[3 * c[0] + 1], x[3 * c[0] + 2]),
                                 Vec3f(x[3 * c[1]], x[3 * c[1] + 1], x[3 * c[1] + 2]),
                                 Vec3f(x[3 * c[2]], x[3 * c[2] + 1], x[3 * c[2] + 2]), albedo);
          }
        });
  });
  if (options.table) {
    for (size_t f = 0; f < table_faces.size(); ++f) {
      const std::array<uint32_t, 3>& c = table_faces[f];
      (*colors)[F + f] =
          color(table_corners[c[0]], table_corners[c[1]], table_corners[c[2]], pal.table);
    }
  }
}

void EmbreeRenderer::Render(const Camera& camera, const std::vector<Light>& light_list,
                            const Materials& materials, ViewImages* out) const {
  out->Resize(camera.width, camera.height, impl_->options.half_nocs);
  const PreparedLights lights = PrepareLights(light_list);
  Impl::ViewShading shading;
  shading.lights = &lights;
  shading.mat = &materials;
  shading.palette = Impl::Palette(materials);
  std::vector<uint32_t> flat_colors;
  impl_->FlatColors(camera.CenterInWorld(), lights, materials, shading.palette, &flat_colors);
  if (!flat_colors.empty()) shading.flat_colors = flat_colors.data();
  const Impl::ViewShading* shade = impl_->options.rgb ? &shading : nullptr;
  ForEachTile(camera,
              [&](int tx, int ty) { impl_->TraceTile(camera, tx, ty, shade, out, nullptr); });
}

void EmbreeRenderer::TraceOnly(const Camera& camera, std::vector<float>* depth) const {
  // Every pixel is written, so a reused buffer is not cleared first (the ceiling pays for no
  // more than the full path's ViewImages::Resize does).
  depth->resize(static_cast<size_t>(camera.width) * camera.height);
  ForEachTile(camera,
              [&](int tx, int ty) { impl_->TraceTile(camera, tx, ty, nullptr, nullptr, depth); });
}

}  // namespace vrg
