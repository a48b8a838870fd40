// Render configuration: camera rigs (schema "vrg.rig/1", schemas/rig.schema.json) and lights +
// materials (schema "vrg.lights/1", schemas/lights.schema.json). Both are plain JSON so that a
// recording can be re-rendered with new cameras and lights at any time; both are copied verbatim
// into the render store's attributes. Errors name the file and the field.
#pragma once

#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/status.h"
#include "render/camera.h"

namespace vrg {

// A ring of cameras around the garment, drawn once per video from the rig seed and the video's
// id: VR-Folding's 4 views 90 degrees apart, distance U[1.4, 1.6] m, pitch U[40, 70] degrees
// (down from horizontal), random yaw.
struct RingSpec {
  int views = 4;
  std::array<double, 2> distance_m{1.4, 1.6};
  std::array<double, 2> pitch_deg{40, 70};
  std::array<double, 2> yaw_deg{0, 360};  // of the first view; the others follow at 360/views
  // Look-at target: the centre of the garment's bounding box in the first rendered frame, or a
  // fixed world point.
  std::optional<Vec3d> target;
  Camera intrinsics;  // fx, fy, cx, cy, width, height, near, far (pose ignored)
};

struct RigConfig {
  std::vector<Camera> cameras;   // fixed cameras, or
  std::optional<RingSpec> ring;  // a ring drawn per video
  uint64_t seed = 0;
  nlohmann::json source;  // the JSON it came from (stored with every render)
};

// "vrfolding" (the VR-Folding ring at 640x480 with the scanner's field of view), "scanner" (the
// ring at the original 2064x1544 scanner intrinsics), or a path to a rig JSON file (or a combined
// render configuration). An unknown name lists the presets; invalid JSON names line and column.
StatusOr<RigConfig> LoadRig(const std::string& name_or_path);
StatusOr<RigConfig> ParseRig(const nlohmann::json& j, const std::string& file);
nlohmann::json BuiltinRigJson(const std::string& name);  // null if unknown

// The cameras for one video: fixed ones as given; a ring drawn from Rng(seed) forked by
// `video_key`.
std::vector<Camera> ResolveCameras(const RigConfig& rig, uint64_t video_key,
                                   const Vec3d& garment_center);

enum class LightType { kAmbient, kDirectional, kPoint };
struct Light {
  LightType type = LightType::kAmbient;
  Vec3d color{1, 1, 1};
  double intensity = 1;
  Vec3d direction{0, -1, 0};  // directional: the direction light travels (world)
  Vec3d position;             // point
  bool cast_shadows = false;
};

// An image texture, decoded to linear RGB (row 0 = top of the image).
struct Texture {
  int width = 0, height = 0;
  std::vector<float> rgb;  // (H, W, 3) linear
  std::string path;
  // Nearest texel at (u, v), wrapping (u right, v down the image).
  Vec3d Sample(double u, double v) const;
};
// Loads a PNG or JPEG; errors name the file.
StatusOr<std::shared_ptr<const Texture>> LoadTexture(const std::string& path);

struct Materials {
  // Linear RGB in [0, 1]. VR-Garment colours the garment green in front, orange at the back.
  Vec3d garment_front{0.16, 0.55, 0.16};
  Vec3d garment_back{0.95, 0.50, 0.10};
  Vec3d table{0.78, 0.76, 0.70};
  Vec3d hand{0.85, 0.68, 0.58};
  Vec3d background{0.15, 0.15, 0.17};
  // Optional image texture on the garment, mapped by the pattern-plane coordinates of the rest
  // pose (canonical x right, z up) in units of texture_scale_m per image (tiling); `texture_tint`
  // multiplies it by the front/back colours.
  std::shared_ptr<const Texture> garment_texture;
  double texture_scale_m = 0.25;
  bool texture_tint = false;
};

struct LightsConfig {
  std::vector<Light> lights;
  Materials materials;
  // Randomisation per video (seeded by `seed` and the video): light intensities scaled by
  // U[1 - intensity_jitter, 1 + intensity_jitter], directional lights turned by up to
  // direction_jitter_deg.
  uint64_t seed = 0;
  double intensity_jitter = 0;
  double direction_jitter_deg = 0;
  // Materials per video: each linear channel of the garment's front and back colours (and of the
  // table's) moved by U[-jitter, jitter], clamped to [0, 1]; one of `garment_textures` (none when
  // empty) drawn uniformly.
  double garment_color_jitter = 0;
  double table_color_jitter = 0;
  std::vector<std::shared_ptr<const Texture>> garment_textures;
  nlohmann::json source;
};

// A combined render configuration, as `render --print-config` prints it:
// {"schema": "vrg.render_config/1", "rig": {...}, "lights": {...}}. LoadRig and LoadLights accept
// it in place of a rig or lights file and take their member.
inline constexpr const char* kRenderConfigSchema = "vrg.render_config/1";
nlohmann::json RenderConfigJson(const RigConfig& rig, const LightsConfig& lights);

// "default" (ambient + two directional lights, no randomisation) or a path to a lights JSON.
StatusOr<LightsConfig> LoadLights(const std::string& name_or_path);
StatusOr<LightsConfig> ParseLights(const nlohmann::json& j, const std::string& file);
nlohmann::json DefaultLightsJson();
// The lights for one video, after randomisation.
std::vector<Light> ResolveLights(const LightsConfig& config, uint64_t video_key);
// The materials for one video, after randomisation.
Materials ResolveMaterials(const LightsConfig& config, uint64_t video_key);
// What was drawn for a video (the render store's `drawn` attribute): every light after
// randomisation and the materials (colours, the texture's path and scale).
nlohmann::json DrawnJson(const std::vector<Light>& lights, const Materials& materials);

}  // namespace vrg
