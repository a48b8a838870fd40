// The Embree ray-tracing backend (Embree 3 API, embree.org/api.html): one top-level scene (build
// quality LOW, DYNAMIC | ROBUST) holding the table (static box), the garment (triangles on a
// shared vertex buffer, refit every frame) and each hand's joints (spheres); primary rays in
// 4x4 packets (rtcIntersect16, COHERENT) over 64x8-pixel tiles spread over a TBB arena, each
// shaded into a per-thread tile buffer and streamed to the images (whole cache lines, non-temporal
// stores). Tiles write disjoint pixels, so the output does not depend on the thread count.
//
// Per view: RGB (u8, direct lighting: ambient + Lambert from each light, optional hard shadows),
// depth (float32 z along the optical axis in metres, 0 where nothing is hit), instance mask and
// NOCS (barycentric interpolation of the per-vertex NOCS; NaN off the garment), as float32 or, for
// the render store (`RendererOptions::half_nocs`), as IEEE half rounded to nearest even: the
// store keeps half, and writing it directly halves the NOCS bytes written per pixel.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <new>
#include <vector>

#include "core/hand_pose.h"
#include "core/status.h"
#include "render/camera.h"
#include "render/render_config.h"
#include "sim/model/cloth_sim_options.h"
#include "sim/model/garment_asset.h"

namespace vrg {

// Instance mask values.
enum MaskLabel : uint8_t {
  kMaskBackground = 0,
  kMaskGarment = 1,
  kMaskTable = 2,
  kMaskLeftHand = 3,
  kMaskRightHand = 4,
};

// Storage that starts on a 64-byte cache line, so that image rows of whole lines can be streamed
// to without a partial line at their start.
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}  // NOLINT: rebinding, as std::allocator
  T* allocate(size_t n) {
    return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{64}));
  }
  void deallocate(T* p, size_t) { ::operator delete (p, std::align_val_t{64}); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const CacheLineAllocator<U>&) const {
    return false;
  }
};
template <class T>
using ImageBuffer = std::vector<T, CacheLineAllocator<T>>;

struct ViewImages {
  int width = 0, height = 0;
  ImageBuffer<uint8_t> rgb;         // (H, W, 3) sRGB-encoded
  ImageBuffer<float> depth;         // (H, W) z-depth (m), 0 = no hit
  ImageBuffer<uint8_t> mask;        // (H, W) MaskLabel
  ImageBuffer<float> nocs;          // (H, W, 3), NaN where mask != garment; empty if half
  ImageBuffer<uint16_t> nocs_half;  // (H, W, 3), the same as IEEE half; empty unless half
  // (H, W) a depth sensor's z-depth (m), 0 = no return (render/depth_noise.h); empty when none:
  // fusion takes it over `depth` when it is there.
  ImageBuffer<float> depth_noisy;
  // Allocates (and clears) only when the size or the NOCS type changes.
  void Resize(int w, int h, bool half_nocs = false);
  Vec3f Nocs(size_t pixel) const;  // from whichever NOCS buffer is in use
};

struct RendererOptions {
  int threads = 0;         // tracing threads; 0 = all cores
  bool shadows = true;     // hard shadows for lights with cast_shadows
  bool rgb = true;         // false: labels only (depth, mask, NOCS)
  bool table = true;       // render the table
  bool hands = true;       // render the hands
  bool half_nocs = false;  // NOCS into ViewImages::nocs_half instead of ::nocs
  Status Check() const;
};

class EmbreeRenderer {
 public:
  // The table comes from `sim` (top height and size).
  static StatusOr<std::unique_ptr<EmbreeRenderer>> Create(const GarmentAsset& garment,
                                                          const ClothSimOptions& sim,
                                                          const RendererOptions& options);
  ~EmbreeRenderer();
  EmbreeRenderer(const EmbreeRenderer&) = delete;
  EmbreeRenderer& operator=(const EmbreeRenderer&) = delete;

  // Moves the garment (world positions, one per asset vertex) and the hands; refits and commits.
  Status SetFrame(const std::vector<Vec3f>& garment_world, const std::array<HandInput, 2>& hands);
  void Render(const Camera& camera, const std::vector<Light>& lights, const Materials& materials,
              ViewImages* out) const;
  // Primary visibility only (depth, no labels, no shading): the tracing ceiling for the benchmark.
  void TraceOnly(const Camera& camera, std::vector<float>* depth) const;

  int threads() const;

 private:
  struct Impl;
  // Lights in the form the tile loop uses: ambient summed, unshadowed directional lights as floats
  // (shaded over 16 lanes at once), the rest (point lights, shadow casters) per lane.
  struct PreparedLights {
    float ambient[3] = {0, 0, 0};
    struct Directional {
      float to_light[3], color[3];
    };
    std::vector<Directional> directional;
    struct Shadowed {
      bool point = false, cast_shadows = false;
      Vec3d direction, position, color;
    };
    std::vector<Shadowed> shadowed;
    std::vector<int> point;
    bool shadowed_directional = false;
  };
  static PreparedLights PrepareLights(const std::vector<Light>& lights);
  // Calls fn(tile_x, tile_y) for every tile's top-left pixel, over the TBB arena.
  void ForEachTile(const Camera& camera, const std::function<void(int, int)>& fn) const;
  explicit EmbreeRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vrg
