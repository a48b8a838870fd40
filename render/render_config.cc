#include "render/render_config.h"

#include <stb_image.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/file_util.h"
#include "core/random.h"
#include "recording/json_fields.h"

namespace vrg {
namespace {

using nlohmann::json;

constexpr double kDeg = M_PI / 180;

void ParseIntrinsics(const json& j, const std::string& path, JsonFields* f, Camera* c) {
  c->width = static_cast<int>(f->Int(j, "width", path));
  c->height = static_cast<int>(f->Int(j, "height", path));
  c->fx = f->Number(j, "fx", path);
  c->fy = f->Number(j, "fy", path);
  c->cx = f->Number(j, "cx", path);
  c->cy = f->Number(j, "cy", path);
  if (f->Has(j, "near_m")) c->near_m = f->Number(j, "near_m", path);
  if (f->Has(j, "far_m")) c->far_m = f->Number(j, "far_m", path);
  if (!f->ok()) return;
  if (c->width < 1 || c->width > 16384 || c->height < 1 || c->height > 16384)
    f->Fail(JsonFields::Join(path, "width"), "width and height must be in [1, 16384]");
  else if (!(c->fx > 0) || !(c->fy > 0))
    f->Fail(JsonFields::Join(path, "fx"), "focal lengths must be > 0");
  else if (!(c->near_m > 0 && c->far_m > c->near_m))
    f->Fail(JsonFields::Join(path, "near_m"), "need 0 < near_m < far_m");
}

LightType ParseLightType(const std::string& s, const std::string& path, JsonFields* f) {
  if (s == "ambient") return LightType::kAmbient;
  if (s == "directional") return LightType::kDirectional;
  if (s == "point") return LightType::kPoint;
  f->Fail(path, "unknown light type \"" + s + "\" (ambient, directional, point)");
  return LightType::kAmbient;
}

// A rig or lights file, or the `member` ("rig", "lights") of a combined render configuration.
// A name that is neither a preset nor an existing file lists the presets.
StatusOr<json> LoadConfigFile(const std::string& path, const char* member, const char* presets) {
  if (!std::filesystem::exists(path)) {
    return Status::NotFound("--" + std::string(member) + " '" + path + "': not a preset (" +
                            presets + ") and no such file");
  }
  VRG_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  VRG_ASSIGN_OR_RETURN(json j, ParseJsonDocument(text, path));
  if (j.is_object() && j.value("schema", "") == kRenderConfigSchema) {
    if (!j.contains(member) || !j[member].is_object())
      return Status::AtField(StatusCode::kInvalidArgument, path, member, "missing");
    return j[member];
  }
  return j;
}

}  // namespace

Vec3d Texture::Sample(double u, double v) const {
  auto wrap = [](double x, int n) {
    const double f = x - std::floor(x);
    return std::min(n - 1, static_cast<int>(f * n));
  };
  const int x = wrap(u, width), y = wrap(v, height);
  const float* p = &rgb[3 * (static_cast<size_t>(y) * width + x)];
  return {p[0], p[1], p[2]};
}

StatusOr<std::shared_ptr<const Texture>> LoadTexture(const std::string& path) {
  int w = 0, h = 0, n = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
  if (!data) {
    return Status::InvalidArgument(path + ": cannot read the texture: " +
                                   (stbi_failure_reason() ? stbi_failure_reason() : "unknown"));
  }
  auto t = std::make_shared<Texture>();
  t->width = w;
  t->height = h;
  t->path = path;
  t->rgb.resize(static_cast<size_t>(w) * h * 3);
  float lut[256];
  for (int i = 0; i < 256; ++i) {
    const double c = i / 255.0;
    lut[i] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
  }
  for (size_t i = 0; i < t->rgb.size(); ++i) t->rgb[i] = lut[data[i]];
  stbi_image_free(data);
  return std::shared_ptr<const Texture>(t);
}

json BuiltinRigJson(const std::string& name) {
  // The scanner's intrinsics (2064x1544); "vrfolding" keeps its field of view at 640x480.
  const double sfx = 2308.8, sfy = 2309.0, scx = 1036.6, scy = 779.1;
  json intr;
  if (name == "vrfolding") {
    const double s = 640.0 / 2064.0;
    intr = {{"width", 640},  {"height", 480}, {"fx", sfx * s},
            {"fy", sfy * s}, {"cx", 319.5},   {"cy", 239.5}};
  } else if (name == "scanner") {
    intr = {{"width", 2064}, {"height", 1544}, {"fx", sfx}, {"fy", sfy}, {"cx", scx}, {"cy", scy}};
  } else {
    return nullptr;
  }
  intr["near_m"] = 0.05;
  intr["far_m"] = 10.0;
  return {{"schema", "vrg.rig/1"},
          {"preset", name},
          {"seed", 0},
          {"ring",
           {{"views", 4},
            {"distance_m", {1.4, 1.6}},
            {"pitch_deg", {40, 70}},
            {"yaw_deg", {0, 360}},
            {"target", "garment"},
            {"intrinsics", intr}}}};
}

StatusOr<RigConfig> ParseRig(const json& j, const std::string& file) {
  JsonFields f(file);
  RigConfig rig;
  rig.source = j;
  if (!j.is_object()) return Status::InvalidArgument(file + ": a rig must be a JSON object");
  const std::string schema = f.String(j, "schema", "");
  if (f.ok() && schema != "vrg.rig/1")
    f.Fail("schema", "expected \"vrg.rig/1\", got \"" + schema + "\"");
  if (f.Has(j, "seed")) rig.seed = f.UInt(j, "seed", "");
  const bool has_ring = f.Has(j, "ring"), has_cameras = f.Has(j, "cameras");
  if (f.ok() && has_ring == has_cameras)
    f.Fail("cameras", "give exactly one of 'cameras' (fixed) or 'ring' (drawn per video)");
  if (f.ok() && has_ring) {
    const json& r = j["ring"];
    RingSpec ring;
    ring.views = static_cast<int>(f.Int(r, "views", "ring"));
    if (f.ok() && (ring.views < 1 || ring.views > 64)) f.Fail("ring.views", "must be in [1, 64]");
    ring.distance_m = f.Range(r, "distance_m", "ring");
    ring.pitch_deg = f.Range(r, "pitch_deg", "ring");
    if (f.Has(r, "yaw_deg")) ring.yaw_deg = f.Range(r, "yaw_deg", "ring");
    if (f.ok() && !(ring.distance_m[0] > 0)) f.Fail("ring.distance_m", "must be > 0");
    if (f.ok() && (ring.pitch_deg[0] < -89 || ring.pitch_deg[1] > 89))
      f.Fail("ring.pitch_deg", "must be within [-89, 89]");
    if (f.Has(r, "target") && !(r["target"].is_string() && r["target"] == "garment")) {
      ring.target = f.Vec3(r, "target", "ring");
    }
    if (const json* in = f.Member(r, "intrinsics", "ring")) {
      ParseIntrinsics(*in, "ring.intrinsics", &f, &ring.intrinsics);
    }
    rig.ring = ring;
  }
  if (f.ok() && has_cameras) {
    const json& cams = j["cameras"];
    if (!cams.is_array() || cams.empty()) f.Fail("cameras", "expected a non-empty array");
    for (size_t i = 0; f.ok() && i < cams.size(); ++i) {
      const std::string path = "cameras[" + std::to_string(i) + "]";
      Camera c;
      c.name = f.Has(cams[i], "name") ? f.String(cams[i], "name", path) : "cam" + std::to_string(i);
      ParseIntrinsics(cams[i], path, &f, &c);
      if (f.Has(cams[i], "look_at")) {
        const json& la = cams[i]["look_at"];
        const Vec3d eye = f.Vec3(la, "eye", path + ".look_at");
        const Vec3d target = f.Vec3(la, "target", path + ".look_at");
        const Vec3d up = f.Has(la, "up") ? f.Vec3(la, "up", path + ".look_at") : Vec3d(0, 1, 0);
        if (f.ok() && Norm(target - eye) < 1e-9) f.Fail(path + ".look_at", "eye equals target");
        if (f.ok()) c.cam_from_world = LookAt(eye, target, up);
      } else if (const json* cw = f.Member(cams[i], "cam_from_world", path)) {
        const std::string p = path + ".cam_from_world";
        const json* rot = f.Member(*cw, "R", p);
        const Vec3d t = f.Vec3(*cw, "t", p);
        if (f.ok() && (!rot->is_array() || rot->size() != 9))
          f.Fail(p + ".R", "expected 9 numbers (row-major)");
        double m[9] = {};
        for (size_t k = 0; f.ok() && k < 9; ++k) {
          if (!(*rot)[k].is_number())
            f.Fail(p + ".R", "expected numbers");
          else
            m[k] = (*rot)[k].get<double>();
        }
        if (f.ok()) {
          // Orthonormal with determinant +1?
          const Vec3d r0(m[0], m[1], m[2]), r1(m[3], m[4], m[5]), r2(m[6], m[7], m[8]);
          const double err = std::abs(Dot(r0, r0) - 1) + std::abs(Dot(r1, r1) - 1) +
                             std::abs(Dot(r2, r2) - 1) + std::abs(Dot(r0, r1)) +
                             std::abs(Dot(r0, r2)) + std::abs(Dot(r1, r2));
          if (err > 1e-4 || Dot(Cross(r0, r1), r2) < 0) {
            f.Fail(p + ".R", "is not a rotation matrix");
          } else {
            c.cam_from_world.rotation = MatrixToRotation(m);
            c.cam_from_world.translation = t;
          }
        }
      }
      rig.cameras.push_back(c);
    }
  }
  VRG_RETURN_IF_ERROR(f.status());
  return rig;
}

StatusOr<RigConfig> LoadRig(const std::string& name_or_path) {
  const json builtin = BuiltinRigJson(name_or_path);
  if (!builtin.is_null()) return ParseRig(builtin, name_or_path);
  VRG_ASSIGN_OR_RETURN(const json j, LoadConfigFile(name_or_path, "rig", "vrfolding, scanner"));
  return ParseRig(j, name_or_path);
}

std::vector<Camera> ResolveCameras(const RigConfig& rig, uint64_t video_key,
                                   const Vec3d& garment_center) {
  if (!rig.ring) return rig.cameras;
  const RingSpec& r = *rig.ring;
  Rng rng = Rng(rig.seed).Fork(video_key);
  const double distance = rng.Uniform(r.distance_m[0], r.distance_m[1]);
  const double pitch = rng.Uniform(r.pitch_deg[0], r.pitch_deg[1]) * kDeg;
  const double yaw0 = rng.Uniform(r.yaw_deg[0], r.yaw_deg[1]) * kDeg;
  const Vec3d target = r.target ? *r.target : garment_center;
  std::vector<Camera> cams;
  for (int v = 0; v < r.views; ++v) {
    Camera c = r.intrinsics;
    c.name = "cam" + std::to_string(v);
    const double yaw = yaw0 + 2 * M_PI * v / r.views;
    const Vec3d eye =
        target + Vec3d(distance * std::cos(pitch) * std::sin(yaw), distance * std::sin(pitch),
                       distance * std::cos(pitch) * std::cos(yaw));
    c.cam_from_world = LookAt(eye, target, {0, 1, 0});
    cams.push_back(c);
  }
  return cams;
}

json DefaultLightsJson() {
  return {
      {"schema", "vrg.lights/1"},
      {"lights",
       {{{"type", "ambient"}, {"color", {1, 1, 1}}, {"intensity", 0.35}},
        {{"type", "directional"}, {"direction", {-0.3, -1.0, -0.4}}, {"intensity", 0.6}},
        {{"type", "directional"}, {"direction", {0.5, -0.6, 0.6}}, {"intensity", 0.25}}}},
      {"materials",
       {{"garment_front", {0.16, 0.55, 0.16}},
        {"garment_back", {0.95, 0.50, 0.10}},
        {"table", {0.78, 0.76, 0.70}},
        {"hand", {0.85, 0.68, 0.58}},
        {"background", {0.15, 0.15, 0.17}}}},
      {"randomization", {{"seed", 0}, {"intensity_jitter", 0.0}, {"direction_jitter_deg", 0.0}}}};
}

namespace {

// An image named by the lights `file`: relative to it, and inside its folder (a lights file names
// no file elsewhere: "../", absolute paths).
StatusOr<std::shared_ptr<const Texture>> LoadTextureBeside(const std::string& file,
                                                           const std::string& tex) {
  const std::filesystem::path base = std::filesystem::path(file).parent_path();
  const std::string full = (base / tex).string();
  if (!PathInsideFolder(full, base.string()))
    return Status::InvalidArgument("'" + tex + "' lies outside the lights file's folder; refused");
  return LoadTexture(full);
}

// randomization.garment_textures: images, one drawn per video.
void ParseTextureList(const json& list, const std::string& file, JsonFields* f, LightsConfig* c) {
  if (!list.is_array()) return f->Fail("randomization.garment_textures", "expected an array");
  for (size_t i = 0; f->ok() && i < list.size(); ++i) {
    const std::string field = "randomization.garment_textures[" + std::to_string(i) + "]";
    if (!list[i].is_string()) return f->Fail(field, "expected a path");
    StatusOr<std::shared_ptr<const Texture>> t =
        LoadTextureBeside(file, list[i].get<std::string>());
    if (!t.ok()) return f->Fail(field, t.status().message());
    c->garment_textures.push_back(*t);
  }
}

// materials.garment_texture: the image (relative to the lights file and inside its folder), its
// scale and tint.
void ParseGarmentTexture(const json& t, const std::string& file, JsonFields* f,
                         Materials* materials) {
  const std::string tex = f->String(t, "path", "materials.garment_texture");
  if (f->Has(t, "scale_m"))
    materials->texture_scale_m = f->Number(t, "scale_m", "materials.garment_texture");
  if (f->Has(t, "tint")) materials->texture_tint = f->Bool(t, "tint", "materials.garment_texture");
  if (f->ok() && !(materials->texture_scale_m > 0))
    f->Fail("materials.garment_texture.scale_m", "must be > 0");
  if (f->ok()) {
    StatusOr<std::shared_ptr<const Texture>> loaded = LoadTextureBeside(file, tex);
    if (!loaded.ok())
      f->Fail("materials.garment_texture.path", loaded.status().message());
    else
      materials->garment_texture = *loaded;
  }
}

}  // namespace

StatusOr<LightsConfig> ParseLights(const json& j, const std::string& file) {
  JsonFields f(file);
  LightsConfig c;
  c.source = j;
  if (!j.is_object()) return Status::InvalidArgument(file + ": lights must be a JSON object");
  const std::string schema = f.String(j, "schema", "");
  if (f.ok() && schema != "vrg.lights/1")
    f.Fail("schema", "expected \"vrg.lights/1\", got \"" + schema + "\"");
  if (const json* ls = f.Member(j, "lights", "")) {
    if (!ls->is_array()) f.Fail("lights", "expected an array");
    for (size_t i = 0; f.ok() && i < ls->size(); ++i) {
      const std::string path = "lights[" + std::to_string(i) + "]";
      const json& l = (*ls)[i];
      Light light;
      light.type = ParseLightType(f.String(l, "type", path), path + ".type", &f);
      if (f.Has(l, "color")) light.color = f.Vec3(l, "color", path);
      light.intensity = f.Number(l, "intensity", path);
      if (f.ok() && light.intensity < 0) f.Fail(path + ".intensity", "must be >= 0");
      if (light.type == LightType::kDirectional) {
        light.direction = f.Vec3(l, "direction", path);
        if (f.ok() && Norm(light.direction) < 1e-9) f.Fail(path + ".direction", "must not be zero");
        if (f.ok()) light.direction = light.direction / Norm(light.direction);
      }
      if (light.type == LightType::kPoint) light.position = f.Vec3(l, "position", path);
      if (f.Has(l, "cast_shadows")) light.cast_shadows = f.Bool(l, "cast_shadows", path);
      c.lights.push_back(light);
    }
  }
  if (f.Has(j, "materials")) {
    const json& m = j["materials"];
    auto color = [&](const char* key, Vec3d* out) {
      if (!f.Has(m, key)) return;
      *out = f.Vec3(m, key, "materials");
      if (f.ok() &&
          (out->x < 0 || out->y < 0 || out->z < 0 || out->x > 1 || out->y > 1 || out->z > 1))
        f.Fail(std::string("materials.") + key, "colours are linear RGB in [0, 1]");
    };
    color("garment_front", &c.materials.garment_front);
    color("garment_back", &c.materials.garment_back);
    color("table", &c.materials.table);
    color("hand", &c.materials.hand);
    color("background", &c.materials.background);
    if (f.Has(m, "garment_texture"))
      ParseGarmentTexture(m["garment_texture"], file, &f, &c.materials);
  }
  if (f.Has(j, "randomization")) {
    const json& r = j["randomization"];
    if (f.Has(r, "seed")) c.seed = f.UInt(r, "seed", "randomization");
    if (f.Has(r, "intensity_jitter"))
      c.intensity_jitter = f.Number(r, "intensity_jitter", "randomization");
    if (f.Has(r, "direction_jitter_deg"))
      c.direction_jitter_deg = f.Number(r, "direction_jitter_deg", "randomization");
    if (f.ok() && (c.intensity_jitter < 0 || c.intensity_jitter > 1))
      f.Fail("randomization.intensity_jitter", "must be in [0, 1]");
    if (f.ok() && (c.direction_jitter_deg < 0 || c.direction_jitter_deg > 90))
      f.Fail("randomization.direction_jitter_deg", "must be in [0, 90]");
    for (auto [key, value] :
         {std::pair<const char*, double*>{"garment_color_jitter", &c.garment_color_jitter},
          {"table_color_jitter", &c.table_color_jitter}}) {
      if (f.Has(r, key)) *value = f.Number(r, key, "randomization");
      if (f.ok() && (*value < 0 || *value > 0.5))
        f.Fail(std::string("randomization.") + key, "must be in [0, 0.5]");
    }
    if (f.ok() && f.Has(r, "garment_textures"))
      ParseTextureList(r["garment_textures"], file, &f, &c);
  }
  VRG_RETURN_IF_ERROR(f.status());
  return c;
}

StatusOr<LightsConfig> LoadLights(const std::string& name_or_path) {
  if (name_or_path == "default") return ParseLights(DefaultLightsJson(), "default");
  VRG_ASSIGN_OR_RETURN(const json j, LoadConfigFile(name_or_path, "lights", "default"));
  return ParseLights(j, name_or_path);
}

json RenderConfigJson(const RigConfig& rig, const LightsConfig& lights) {
  return {{"schema", kRenderConfigSchema}, {"rig", rig.source}, {"lights", lights.source}};
}

std::vector<Light> ResolveLights(const LightsConfig& config, uint64_t video_key) {
  std::vector<Light> out = config.lights;
  Rng rng = Rng(config.seed).Fork(video_key ^ 0x6c69676874ULL);  // "light"
  for (Light& l : out) {
    const double scale = rng.Uniform(1 - config.intensity_jitter, 1 + config.intensity_jitter);
    l.intensity *= scale;
    if (l.type == LightType::kDirectional && config.direction_jitter_deg > 0) {
      const Vec3d axis(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      const double angle = rng.Uniform(0, config.direction_jitter_deg) * kDeg;
      if (Norm(axis) > 1e-6) l.direction = Quatd::FromAxisAngle(axis, angle).Rotate(l.direction);
    }
  }
  return out;
}

Materials ResolveMaterials(const LightsConfig& config, uint64_t video_key) {
  Materials m = config.materials;
  Rng rng = Rng(config.seed).Fork(video_key ^ 0x6d6174657269616cULL);  // "material"
  auto jitter = [&](Vec3d* c, double amount) {
    if (amount <= 0) return;
    for (double* ch : {&c->x, &c->y, &c->z})
      *ch = std::clamp(*ch + rng.Uniform(-amount, amount), 0.0, 1.0);
  };
  jitter(&m.garment_front, config.garment_color_jitter);
  jitter(&m.garment_back, config.garment_color_jitter);
  jitter(&m.table, config.table_color_jitter);
  if (!config.garment_textures.empty()) {
    m.garment_texture = config.garment_textures[rng.UniformInt(config.garment_textures.size())];
  }
  return m;
}

nlohmann::json DrawnJson(const std::vector<Light>& lights, const Materials& m) {
  static const char* kTypes[] = {"ambient", "directional", "point"};
  json ls = json::array();
  for (const Light& l : lights) {
    json j = {{"type", kTypes[static_cast<int>(l.type)]},
              {"color", {l.color.x, l.color.y, l.color.z}},
              {"intensity", l.intensity},
              {"cast_shadows", l.cast_shadows}};
    if (l.type == LightType::kDirectional)
      j["direction"] = {l.direction.x, l.direction.y, l.direction.z};
    if (l.type == LightType::kPoint) j["position"] = {l.position.x, l.position.y, l.position.z};
    ls.push_back(j);
  }
  auto rgb = [](const Vec3d& c) { return json{c.x, c.y, c.z}; };
  json mats = {
      {"garment_front", rgb(m.garment_front)},
      {"garment_back", rgb(m.garment_back)},
      {"table", rgb(m.table)},
      {"hand", rgb(m.hand)},
      {"background", rgb(m.background)},
      {"garment_texture", m.garment_texture ? json(m.garment_texture->path) : json(nullptr)}};
  if (m.garment_texture) mats["texture_scale_m"] = m.texture_scale_m;
  return {{"lights", ls}, {"materials", mats}};
}

}  // namespace vrg
