#include "render/embree_renderer.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>

#include "core/options.h"

namespace vrg {

void ViewImages::Resize(int w, int h) {
  // Render overwrites every pixel of every channel, so a same-sized image is reused as is.
  if (w == width && h == height && depth.size() == static_cast<size_t>(w) * h) return;
  width = w;
  height = h;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  rgb.assign(3 * n, 0);
  depth.assign(n, 0.f);
  mask.assign(n, kMaskBackground);
  nocs.assign(3 * n, std::numeric_limits<float>::quiet_NaN());
}

Status RendererOptions::Check() const {
  return CheckOption(threads >= 0 && threads <= 256, "RendererOptions.threads",
                     "must be in [0, 256] (0 = all cores)");
}

namespace {

constexpr int kTile = 16;  // pixels per tile side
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
  std::vector<Vec3f> nocs;
  std::vector<Vec3f> front_weight;  // per vertex: (front, back, seam) weights for the colour
  std::vector<Vec3f> pattern;       // per vertex: rest (x, z, 0), the texture coordinates (m)
  std::unique_ptr<tbb::task_arena> arena;
  int threads = 1;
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

  // Traces one tile; fills the outputs at its pixels.
  void TraceTile(const Camera& cam, int tx, int ty, const PreparedLights* lights,
                 const Materials* mat, ViewImages* out, std::vector<float>* depth_only) const;
};

EmbreeRenderer::EmbreeRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EmbreeRenderer::~EmbreeRenderer() = default;
int EmbreeRenderer::threads() const { return impl_->threads; }

StatusOr<std::unique_ptr<EmbreeRenderer>> EmbreeRenderer::Create(const GarmentAsset& garment,
                                                                 const ClothSimOptions& sim,
                                                                 const RendererOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.options = options;
  m.threads = options.threads > 0
                  ? options.threads
                  : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  m.arena = std::make_unique<tbb::task_arena>(m.threads);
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

  // Table: a box, top at table_top_m, centred on x = z = 0.
  if (options.table) {
    RTCGeometry t = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    float* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        t, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 8));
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
    }
    rtcCommitGeometry(t);
    m.table_id = rtcAttachGeometry(m.scene, t);
    rtcReleaseGeometry(t);
  }

  // Garment: shared vertex buffer, refit per frame.
  const size_t n = garment.rest_positions.size();
  if (n == 0 || garment.faces.empty())
    return Status::InvalidArgument("renderer: the garment has no triangles");
  m.garment_vertices.assign(3 * n + 1, 0.f);
  for (const auto& f : garment.faces) {
    for (int k = 0; k < 3; ++k) m.faces.push_back(static_cast<uint32_t>(f[k]));
  }
  m.nocs = garment.nocs;
  m.front_weight.resize(n);
  for (const Vec3f& p : garment.rest_positions) m.pattern.push_back({p.x, p.z, 0});
  for (size_t i = 0; i < n; ++i) {
    const Panel p = i < garment.vertex_panel.size() ? garment.vertex_panel[i] : Panel::kUnknown;
    m.front_weight[i] = p == Panel::kFront  ? Vec3f(1, 0, 0)
                        : p == Panel::kBack ? Vec3f(0, 1, 0)
                                            : Vec3f(0.5f, 0.5f, 0);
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

  if (options.hands) {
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
  {
    std::lock_guard<std::mutex> lock(m.error_mu);
    if (!m.error.empty()) return Status::Internal(m.error);
  }
  return std::unique_ptr<EmbreeRenderer>(new EmbreeRenderer(std::move(impl)));
}

Status EmbreeRenderer::SetFrame(const std::vector<Vec3f>& garment_world,
                                const std::array<HandInput, 2>& hands) {
  Impl& m = *impl_;
  const size_t n = m.front_weight.size();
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

void EmbreeRenderer::Impl::TraceTile(const Camera& cam, int tx, int ty,
                                     const PreparedLights* lights, const Materials* mat,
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
  const bool shade = options.rgb && lights && mat;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Material colours as floats, once per tile (not per pixel).
  const Vec3f col_background = mat ? ToFloat(mat->background) : Vec3f(0, 0, 0);
  const Vec3f col_front = mat ? ToFloat(mat->garment_front) : Vec3f(0, 0, 0);
  const Vec3f col_back = mat ? ToFloat(mat->garment_back) : Vec3f(0, 0, 0);
  const Vec3f col_table = mat ? ToFloat(mat->table) : Vec3f(0, 0, 0);
  const Vec3f col_hand = mat ? ToFloat(mat->hand) : Vec3f(0, 0, 0);
  for (int by = ty; by < std::min(ty + kTile, H); by += kBlock) {
    for (int bx = tx; bx < std::min(tx + kTile, W); bx += kBlock) {
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      for (int k = 0; k < 16; ++k) {
        const int u = bx + (k & 3), v = by + (k >> 2);
        valid[k] = (u < W && v < H) ? -1 : 0;
        const Vec3d d = ex * u + ey * v + ez;  // camera-frame z = 1: t is z-depth
        rh.ray.org_x[k] = static_cast<float>(origin.x);
        rh.ray.org_y[k] = static_cast<float>(origin.y);
        rh.ray.org_z[k] = static_cast<float>(origin.z);
        rh.ray.dir_x[k] = static_cast<float>(d.x);
        rh.ray.dir_y[k] = static_cast<float>(d.y);
        rh.ray.dir_z[k] = static_cast<float>(d.z);
        rh.ray.tnear[k] = static_cast<float>(cam.near_m);
        rh.ray.tfar[k] = static_cast<float>(cam.far_m);
        rh.ray.time[k] = 0;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = static_cast<unsigned>(k);
        rh.ray.flags[k] = 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &ctx, &rh);
      // Labels, depth, NOCS and albedo per lane.
      alignas(64) float ar[16], ag[16], ab[16], hitf[16];
      for (int k = 0; k < 16; ++k) {
        ar[k] = ag[k] = ab[k] = 0;
        hitf[k] = 0;
        if (!valid[k]) continue;
        const int u = bx + (k & 3), v = by + (k >> 2);
        const size_t px = static_cast<size_t>(v) * W + u;
        const unsigned geom = rh.hit.geomID[k];
        const bool hit = geom != RTC_INVALID_GEOMETRY_ID;
        const float t = hit ? rh.ray.tfar[k] : 0.f;
        if (depth_only) {
          (*depth_only)[px] = t;
          continue;
        }
        out->depth[px] = t;
        const uint8_t label = hit ? Label(geom) : static_cast<uint8_t>(kMaskBackground);
        out->mask[px] = label;
        Vec3f albedo = mat ? col_background : Vec3f(0, 0, 0);
        if (label == kMaskGarment) {
          const uint32_t prim = rh.hit.primID[k];
          const float bu = rh.hit.u[k], bv = rh.hit.v[k], bw = 1.f - bu - bv;
          const uint32_t i0 = faces[3 * prim], i1 = faces[3 * prim + 1], i2 = faces[3 * prim + 2];
          const Vec3f n = nocs[i0] * bw + nocs[i1] * bu + nocs[i2] * bv;
          out->nocs[3 * px + 0] = n.x;
          out->nocs[3 * px + 1] = n.y;
          out->nocs[3 * px + 2] = n.z;
          if (mat) {
            const Vec3f w = front_weight[i0] * bw + front_weight[i1] * bu + front_weight[i2] * bv;
            albedo = col_front * w.x + col_back * w.y;
            if (mat->garment_texture) {
              // Pattern-plane coordinates: u along canonical x, v down from canonical z.
              const Vec3f q = pattern[i0] * bw + pattern[i1] * bu + pattern[i2] * bv;
              const Vec3f tex = ToFloat(mat->garment_texture->Sample(q.x / mat->texture_scale_m,
                                                                     -q.y / mat->texture_scale_m));
              albedo = mat->texture_tint
                           ? Vec3f(albedo.x * tex.x, albedo.y * tex.y, albedo.z * tex.z)
                           : tex;
            }
          }
        } else {
          out->nocs[3 * px + 0] = out->nocs[3 * px + 1] = out->nocs[3 * px + 2] = nan;
          if (label == kMaskTable && mat) albedo = col_table;
          if ((label == kMaskLeftHand || label == kMaskRightHand) && mat) albedo = col_hand;
        }
        ar[k] = albedo.x, ag[k] = albedo.y, ab[k] = albedo.z;
        hitf[k] = hit ? 1.f : 0.f;
      }
      if (depth_only || !shade) continue;
      // Lighting over the 16 lanes (structure of arrays, float): two-sided Lambert.
      alignas(64) float nx[16], ny[16], nz[16], lr[16], lg[16], lb[16];
      for (int k = 0; k < 16; ++k) {
        float x = rh.hit.Ng_x[k], y = rh.hit.Ng_y[k], z = rh.hit.Ng_z[k];
        const float len2 = x * x + y * y + z * z;
        const float inv = len2 > 0 ? 1.f / std::sqrt(len2) : 0.f;
        const float facing = x * rh.ray.dir_x[k] + y * rh.ray.dir_y[k] + z * rh.ray.dir_z[k];
        const float s = (facing > 0 ? -inv : inv);
        nx[k] = x * s, ny[k] = y * s, nz[k] = z * s;
        lr[k] = lights->ambient[0], lg[k] = lights->ambient[1], lb[k] = lights->ambient[2];
      }
      for (const PreparedLights::Directional& l : lights->directional) {
        for (int k = 0; k < 16; ++k) {
          float lam = nx[k] * l.to_light[0] + ny[k] * l.to_light[1] + nz[k] * l.to_light[2];
          lam = lam > 0 ? lam : 0;
          lr[k] += lam * l.color[0], lg[k] += lam * l.color[1], lb[k] += lam * l.color[2];
        }
      }
      // Point lights and shadowed lights, per lane.
      if (!lights->point.empty() || lights->shadowed_directional) {
        for (int k = 0; k < 16; ++k) {
          if (!valid[k] || hitf[k] == 0) continue;
          const Vec3d dir(rh.ray.dir_x[k], rh.ray.dir_y[k], rh.ray.dir_z[k]);
          const Vec3d nrm(nx[k], ny[k], nz[k]);
          const Vec3d p = origin + dir * static_cast<double>(rh.ray.tfar[k]);
          for (const PreparedLights::Shadowed& l : lights->shadowed) {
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
            if (l.cast_shadows && options.shadows) {
              RTCRay shadow;
              const Vec3d o = p + nrm * 1e-4;
              shadow.org_x = static_cast<float>(o.x);
              shadow.org_y = static_cast<float>(o.y);
              shadow.org_z = static_cast<float>(o.z);
              shadow.dir_x = static_cast<float>(to_light.x);
              shadow.dir_y = static_cast<float>(to_light.y);
              shadow.dir_z = static_cast<float>(to_light.z);
              shadow.tnear = 0;
              shadow.tfar = std::isfinite(dist) ? static_cast<float>(dist) : 1e30f;
              shadow.time = 0;
              shadow.mask = 0xFFFFFFFFu;
              shadow.id = 0;
              shadow.flags = 0;
              RTCIntersectContext sctx;
              rtcInitIntersectContext(&sctx);
              rtcOccluded1(scene, &sctx, &shadow);
              if (shadow.tfar < 0) continue;  // occluded
            }
            const double w = lambert * falloff;
            lr[k] += static_cast<float>(w * l.color.x);
            lg[k] += static_cast<float>(w * l.color.y);
            lb[k] += static_cast<float>(w * l.color.z);
          }
        }
      }
      const SrgbTable& srgb = Srgb();
      for (int k = 0; k < 16; ++k) {
        if (!valid[k]) continue;
        const int u = bx + (k & 3), v = by + (k >> 2);
        const size_t px = static_cast<size_t>(v) * W + u;
        const float lit = hitf[k];
        // Background pixels keep their colour; hit pixels get albedo x light.
        const float r = ar[k] * (lit * lr[k] + (1 - lit)), g = ag[k] * (lit * lg[k] + (1 - lit)),
                    b = ab[k] * (lit * lb[k] + (1 - lit));
        out->rgb[3 * px + 0] = srgb(r);
        out->rgb[3 * px + 1] = srgb(g);
        out->rgb[3 * px + 2] = srgb(b);
      }
    }
  }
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
  const int tiles_x = (camera.width + kTile - 1) / kTile;
  const int tiles_y = (camera.height + kTile - 1) / kTile;
  impl_->arena->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y),
                      [&](const tbb::blocked_range<int>& r) {
                        for (int t = r.begin(); t != r.end(); ++t) {
                          fn((t % tiles_x) * kTile, (t / tiles_x) * kTile);
                        }
                      });
  });
}

void EmbreeRenderer::Render(const Camera& camera, const std::vector<Light>& light_list,
                            const Materials& materials, ViewImages* out) const {
  out->Resize(camera.width, camera.height);
  const PreparedLights lights = PrepareLights(light_list);
  ForEachTile(camera, [&](int tx, int ty) {
    impl_->TraceTile(camera, tx, ty, &lights, &materials, out, nullptr);
  });
}

void EmbreeRenderer::TraceOnly(const Camera& camera, std::vector<float>* depth) const {
  depth->assign(static_cast<size_t>(camera.width) * camera.height, 0.f);
  ForEachTile(camera, [&](int tx, int ty) {
    impl_->TraceTile(camera, tx, ty, nullptr, nullptr, nullptr, depth);
  });
}

}  // namespace vrg
