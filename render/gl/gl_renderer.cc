#include "render/gl/gl_renderer.h"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/gl/gl_shaders.h"
#include "zarr/zarr_store.h"

namespace vrg {
namespace {

// The color attachments: sRGB colour, z-depth, NOCS, mask.
constexpr GLenum kTargets[4] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2,
                                GL_COLOR_ATTACHMENT3};
constexpr int kMaxLights = 8;

StatusOr<GLuint> CompileShader(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok) return s;
  char log[2048] = {};
  glGetShaderInfoLog(s, sizeof(log), nullptr, log);
  glDeleteShader(s);
  return Status::Internal(std::string("GL: shader does not compile: ") + log);
}

StatusOr<GLuint> LinkProgram() {
  VRG_ASSIGN_OR_RETURN(const GLuint vs, CompileShader(GL_VERTEX_SHADER, kSceneVertexShader));
  VRG_ASSIGN_OR_RETURN(const GLuint fs, CompileShader(GL_FRAGMENT_SHADER, kSceneFragmentShader));
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (ok) return p;
  char log[2048] = {};
  glGetProgramInfoLog(p, sizeof(log), nullptr, log);
  glDeleteProgram(p);
  return Status::Internal(std::string("GL: shaders do not link: ") + log);
}

// A unit icosphere subdivided `levels` times (320 faces at 2).
void Icosphere(int levels, std::vector<float>* v, std::vector<uint32_t>* f) {
  const float t = (1.f + std::sqrt(5.f)) / 2;
  std::vector<Vec3f> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                          {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                          {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<uint32_t, 3>> faces = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::vector<std::array<uint32_t, 3>> next;
    for (const auto& tri : faces) {
      uint32_t mid[3];
      for (int e = 0; e < 3; ++e) {
        p.push_back((p[tri[e]] + p[tri[(e + 1) % 3]]) * 0.5f);
        mid[e] = static_cast<uint32_t>(p.size() - 1);
      }
      next.push_back({tri[0], mid[0], mid[2]});
      next.push_back({tri[1], mid[1], mid[0]});
      next.push_back({tri[2], mid[2], mid[1]});
      next.push_back({mid[0], mid[1], mid[2]});
    }
    faces = std::move(next);
  }
  for (const Vec3f& q : p) {
    const float n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    v->insert(v->end(), {q.x / n, q.y / n, q.z / n});
  }
  for (const auto& tri : faces) f->insert(f->end(), tri.begin(), tri.end());
}

struct Mesh {
  GLuint vao = 0, positions = 0, attributes = 0, indices = 0;
  GLsizei count = 0;
};

}  // namespace

struct GlRenderer::Impl {
  std::unique_ptr<GlContext> context;
  RendererOptions options;
  GLuint program = 0;
  Mesh garment, table, sphere;
  GLuint sphere_instances = 0;
  std::array<std::vector<float>, 2> spheres;  // per hand: centre and radius per joint
  std::array<bool, 2> hand_active{false, false};
  size_t vertices = 0;
  GLuint fbo = 0, depth_buffer = 0;
  GLuint targets[4] = {0, 0, 0, 0};
  int width = 0, height = 0;
  bool wireframe = false;
  std::vector<uint8_t> rgba;
  std::vector<float> floats;

  void CreateMesh(Mesh* m, const std::vector<float>& positions, const std::vector<float>* attrs,
                  const std::vector<uint32_t>& faces, GLenum usage);
  Status ResizeTargets(int w, int h);
  void SetUniforms(const Camera& camera, const std::vector<Light>& lights);
  void Draw(const Materials& materials);
  void ReadBack(ViewImages* out);
};

void GlRenderer::Impl::CreateMesh(Mesh* m, const std::vector<float>& positions,
                                  const std::vector<float>* attrs,
                                  const std::vector<uint32_t>& faces, GLenum usage) {
  glGenVertexArrays(1, &m->vao);
  glBindVertexArray(m->vao);
  glGenBuffers(1, &m->positions);
  glBindBuffer(GL_ARRAY_BUFFER, m->positions);
  glBufferData(GL_ARRAY_BUFFER, positions.size() * 4, positions.data(), usage);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  if (attrs) {
    glGenBuffers(1, &m->attributes);
    glBindBuffer(GL_ARRAY_BUFFER, m->attributes);
    glBufferData(GL_ARRAY_BUFFER, attrs->size() * 4, attrs->data(), GL_STATIC_DRAW);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(1);
  }
  glGenBuffers(1, &m->indices);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m->indices);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, faces.size() * 4, faces.data(), GL_STATIC_DRAW);
  m->count = static_cast<GLsizei>(faces.size());
}

Status GlRenderer::Impl::ResizeTargets(int w, int h) {
  if (w == width && h == height && fbo) return Status::Ok();
  if (fbo) {
    glDeleteFramebuffers(1, &fbo);
    glDeleteTextures(4, targets);
    glDeleteRenderbuffers(1, &depth_buffer);
  }
  width = w, height = h;
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glGenTextures(4, targets);
  const GLenum internal[4] = {GL_RGBA8, GL_R32F, GL_RGBA32F, GL_R8UI};
  const GLenum format[4] = {GL_RGBA, GL_RED, GL_RGBA, GL_RED_INTEGER};
  const GLenum type[4] = {GL_UNSIGNED_BYTE, GL_FLOAT, GL_FLOAT, GL_UNSIGNED_BYTE};
  for (int i = 0; i < 4; ++i) {
    glBindTexture(GL_TEXTURE_2D, targets[i]);
    glTexImage2D(GL_TEXTURE_2D, 0, internal[i], w, h, 0, format[i], type[i], nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, kTargets[i], GL_TEXTURE_2D, targets[i], 0);
  }
  glGenRenderbuffers(1, &depth_buffer);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_buffer);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_buffer);
  glDrawBuffers(4, kTargets);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    fbo = 0, width = 0, height = 0;  // tried again on the next call
    return Status::Internal("GL: the render targets are not complete");
  }
  return Status::Ok();
}

void GlRenderer::Impl::SetUniforms(const Camera& c, const std::vector<Light>& lights) {
  glUseProgram(program);
  // OpenGL's camera is OpenCV's with y and z negated.
  double r[9];
  RotationToMatrix(c.cam_from_world.rotation, r);
  const Vec3d& t = c.cam_from_world.translation;
  const float sign[3] = {1, -1, -1};
  float view[16] = {};
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) view[col * 4 + row] = sign[row] * float(r[row * 3 + col]);
  }
  view[12] = float(t.x), view[13] = -float(t.y), view[14] = -float(t.z), view[15] = 1;
  glUniformMatrix4fv(glGetUniformLocation(program, "view_from_world"), 1, GL_FALSE, view);
  const std::array<float, 16> clip = ClipFromView(c);
  glUniformMatrix4fv(glGetUniformLocation(program, "clip_from_view"), 1, GL_FALSE, clip.data());
  const Vec3d eye = c.CenterInWorld();
  glUniform3f(glGetUniformLocation(program, "eye"), float(eye.x), float(eye.y), float(eye.z));
  Vec3d ambient;
  std::vector<float> vectors, colors;
  for (const Light& l : lights) {
    const Vec3d color = l.color * l.intensity;
    if (l.type == LightType::kAmbient) {
      ambient = ambient + color;
      continue;
    }
    const Vec3d v = l.type == LightType::kPoint ? l.position : l.direction * -1.0;
    vectors.insert(vectors.end(),
                   {float(v.x), float(v.y), float(v.z), l.type == LightType::kPoint ? 1.f : 0.f});
    colors.insert(colors.end(), {float(color.x), float(color.y), float(color.z)});
  }
  glUniform3f(glGetUniformLocation(program, "ambient"), float(ambient.x), float(ambient.y),
              float(ambient.z));
  const GLsizei n = static_cast<GLsizei>(colors.size() / 3);
  glUniform1i(glGetUniformLocation(program, "light_count"), n);
  if (n > 0) {
    glUniform4fv(glGetUniformLocation(program, "light_vector"), n, vectors.data());
    glUniform3fv(glGetUniformLocation(program, "light_color"), n, colors.data());
  }
}

void GlRenderer::Impl::Draw(const Materials& m) {
  auto rgb = [&](const char* name, const Vec3d& c) {
    glUniform3f(glGetUniformLocation(program, name), float(c.x), float(c.y), float(c.z));
  };
  const GLint label = glGetUniformLocation(program, "label");
  const GLint is_sphere = glGetUniformLocation(program, "is_sphere");
  rgb("albedo_front", m.garment_front);
  rgb("albedo_back", m.garment_back);
  glUniform1i(is_sphere, 0);
  glUniform1ui(label, 1);
  glBindVertexArray(garment.vao);
  glDrawElements(GL_TRIANGLES, garment.count, GL_UNSIGNED_INT, nullptr);
  if (options.table) {
    rgb("albedo", m.table);
    glUniform1ui(label, 2);
    glBindVertexArray(table.vao);
    glVertexAttrib4f(1, 0, 0, 0, 0);
    glDrawElements(GL_TRIANGLES, table.count, GL_UNSIGNED_INT, nullptr);
  }
  if (!options.hands) return;
  rgb("albedo", m.hand);
  glUniform1i(is_sphere, 1);
  glBindVertexArray(sphere.vao);
  glVertexAttrib4f(1, 0, 0, 0, 0);
  for (int h = 0; h < 2; ++h) {
    if (!hand_active[h]) continue;
    glBindBuffer(GL_ARRAY_BUFFER, sphere_instances);
    glBufferData(GL_ARRAY_BUFFER, spheres[h].size() * 4, spheres[h].data(), GL_STREAM_DRAW);
    glUniform1ui(label, h == 0 ? 3 : 4);
    glDrawElementsInstanced(GL_TRIANGLES, sphere.count, GL_UNSIGNED_INT, nullptr, kNumHandJoints);
  }
}

// Every target into the images, rows flipped (GL's row 0 is the bottom one).
void GlRenderer::Impl::ReadBack(ViewImages* out) {
  const size_t n = static_cast<size_t>(width) * height;
  out->Resize(width, height, options.half_nocs);
  glFinish();
  glReadBuffer(kTargets[0]);
  rgba.resize(4 * n);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glReadBuffer(kTargets[3]);
  std::vector<uint8_t> mask(n);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RED_INTEGER, GL_UNSIGNED_BYTE, mask.data());
  glReadBuffer(kTargets[1]);
  std::vector<float> depth(n);
  glReadPixels(0, 0, width, height, GL_RED, GL_FLOAT, depth.data());
  glReadBuffer(kTargets[2]);
  floats.resize(4 * n);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_FLOAT, floats.data());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> nocs(options.half_nocs ? 3 * n : 0);
  for (int y = 0; y < height; ++y) {
    const size_t src = static_cast<size_t>(height - 1 - y) * width, dst = size_t(y) * width;
    for (int x = 0; x < width; ++x) {
      const size_t s = src + x, d = dst + x;
      for (int c = 0; c < 3; ++c) out->rgb[3 * d + c] = rgba[4 * s + c];
      out->mask[d] = mask[s];
      out->depth[d] = mask[s] ? depth[s] : 0.f;
      float* q = options.half_nocs ? &nocs[3 * d] : &out->nocs[3 * d];
      for (int c = 0; c < 3; ++c) q[c] = mask[s] == kMaskGarment ? floats[4 * s + c] : nan;
    }
  }
  if (options.half_nocs) FloatsToHalves(nocs.data(), nocs.size(), out->nocs_half.data());
}

std::array<float, 16> ClipFromView(const Camera& c) {
  const double W = c.width, H = c.height, n = c.near_m, f = c.far_m;
  std::array<float, 16> p{};
  p[0] = float(2 * c.fx / W);
  p[5] = float(2 * c.fy / H);
  p[8] = float(1 - (2 * c.cx + 1) / W);
  p[9] = float((2 * c.cy + 1) / H - 1);
  p[10] = float(-(f + n) / (f - n));
  p[11] = -1;
  p[14] = float(-2 * f * n / (f - n));
  return p;
}

GlRenderer::GlRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GlRenderer::~GlRenderer() = default;

StatusOr<std::unique_ptr<GlRenderer>> GlRenderer::Create(std::unique_ptr<GlContext> context,
                                                         const GarmentAsset& g,
                                                         const ClothSimOptions& sim,
                                                         const RendererOptions& options) {
  VRG_RETURN_IF_ERROR(options.Check());
  auto m = std::make_unique<Impl>();
  m->context = std::move(context);
  m->options = options;
  VRG_RETURN_IF_ERROR(m->context->MakeCurrent());
  VRG_ASSIGN_OR_RETURN(m->program, LinkProgram());
  m->vertices = g.rest_positions.size();
  std::vector<float> positions(3 * m->vertices, 0.f), attrs;
  for (size_t i = 0; i < m->vertices; ++i) {
    const Panel p = i < g.vertex_panel.size() ? g.vertex_panel[i] : Panel::kUnknown;
    attrs.insert(attrs.end(), {g.nocs[i].x, g.nocs[i].y, g.nocs[i].z,
                               p == Panel::kFront  ? 1.f
                               : p == Panel::kBack ? 0.f
                                                   : 0.5f});
  }
  std::vector<uint32_t> faces;
  for (const auto& f : g.faces) faces.insert(faces.end(), f.begin(), f.end());
  m->CreateMesh(&m->garment, positions, &attrs, faces, GL_DYNAMIC_DRAW);
  // The table: the Embree backend's box.
  const float hx = float(sim.table_size_x_m / 2), hz = float(sim.table_size_z_m / 2);
  const float top = float(sim.table_top_m), bottom = float(sim.table_top_m - sim.table_thickness_m);
  std::vector<float> box;
  for (int i = 0; i < 8; ++i)
    box.insert(box.end(), {(i & 1) ? hx : -hx, (i & 2) ? top : bottom, (i & 4) ? hz : -hz});
  const std::vector<uint32_t> box_faces = {2, 3, 7, 2, 7, 6, 0, 4, 5, 0, 5, 1, 0, 1, 3, 0, 3, 2,
                                           4, 6, 7, 4, 7, 5, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
  m->CreateMesh(&m->table, box, nullptr, box_faces, GL_STATIC_DRAW);
  std::vector<float> sphere;
  std::vector<uint32_t> sphere_faces;
  Icosphere(2, &sphere, &sphere_faces);
  m->CreateMesh(&m->sphere, sphere, nullptr, sphere_faces, GL_STATIC_DRAW);
  glGenBuffers(1, &m->sphere_instances);
  glBindBuffer(GL_ARRAY_BUFFER, m->sphere_instances);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
  glVertexAttribDivisor(2, 1);
  glEnableVertexAttribArray(2);
  glBindVertexArray(0);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_CULL_FACE);
  if (glGetError() != GL_NO_ERROR) return Status::Internal("GL: setting up the scene failed");
  return std::unique_ptr<GlRenderer>(new GlRenderer(std::move(m)));
}

Status GlRenderer::SetFrame(const std::vector<Vec3f>& garment_world,
                            const std::array<HandInput, 2>& hands) {
  Impl& m = *impl_;
  if (garment_world.size() != m.vertices) {
    return Status::InvalidArgument("GL renderer: frame has " +
                                   std::to_string(garment_world.size()) +
                                   " vertices, the garment " + std::to_string(m.vertices));
  }
  VRG_RETURN_IF_ERROR(m.context->MakeCurrent());
  glBindBuffer(GL_ARRAY_BUFFER, m.garment.positions);
  glBufferSubData(GL_ARRAY_BUFFER, 0, garment_world.size() * 12, garment_world.data());
  for (int h = 0; h < 2; ++h) {
    const HandInput& in = hands[h];
    m.hand_active[h] = in.active;
    m.spheres[h].clear();
    for (int j = 0; j < kNumHandJoints; ++j) {
      const HandJointPose& jp = in.joints[j];
      const Vec3d p =
          jp.position_valid ? jp.world_from_joint.translation : in.world_from_wrist.translation;
      const double radius = jp.position_valid ? std::max(jp.radius_m, 0.006) : 1e-6;
      m.spheres[h].insert(m.spheres[h].end(), {float(p.x), float(p.y), float(p.z), float(radius)});
    }
  }
  return Status::Ok();
}

Status GlRenderer::Render(const Camera& camera, const std::vector<Light>& lights,
                          const Materials& materials, ViewImages* out) {
  Impl& m = *impl_;
  // What this backend cannot draw is refused rather than left out of a render that claims it.
  if (materials.garment_texture)
    return Status::InvalidArgument("the GL backend draws no garment texture; use --backend embree");
  int non_ambient = 0;
  for (const Light& l : lights) non_ambient += l.type != LightType::kAmbient;
  if (non_ambient > kMaxLights) {
    return Status::InvalidArgument("the GL backend draws at most " + std::to_string(kMaxLights) +
                                   " directional and point lights, the lights have " +
                                   std::to_string(non_ambient) + "; use --backend embree");
  }
  VRG_RETURN_IF_ERROR(m.context->MakeCurrent());
  VRG_RETURN_IF_ERROR(m.ResizeTargets(camera.width, camera.height));
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glViewport(0, 0, camera.width, camera.height);
  auto srgb = [](double c) {
    c = std::clamp(c, 0.0, 1.0);
    return float(c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055);
  };
  const Vec3d& bg = materials.background;
  const float background[4] = {srgb(bg.x), srgb(bg.y), srgb(bg.z), 1};
  const float zero[4] = {0, 0, 0, 0};
  const GLuint no_label[4] = {0, 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, background);
  glClearBufferfv(GL_COLOR, 1, zero);
  glClearBufferfv(GL_COLOR, 2, zero);
  glClearBufferuiv(GL_COLOR, 3, no_label);
  glClear(GL_DEPTH_BUFFER_BIT);
  m.SetUniforms(camera, lights);
  glPolygonMode(GL_FRONT_AND_BACK, m.wireframe ? GL_LINE : GL_FILL);
  m.Draw(materials);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  m.ReadBack(out);
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) return Status::Internal("GL: error " + std::to_string(error));
  return Status::Ok();
}

std::string GlRenderer::Describe() const { return impl_->context->Describe(); }

void GlRenderer::SetDrawOptions(bool wireframe, bool hands) {
  impl_->wireframe = wireframe;
  impl_->options.hands = hands;
}

namespace {

class GlViewRenderer : public ViewRenderer {
 public:
  explicit GlViewRenderer(std::unique_ptr<GlRenderer> r) : r_(std::move(r)) {}
  Status SetFrame(const std::vector<Vec3f>& garment_world,
                  const std::array<HandInput, 2>& hands) override {
    return r_->SetFrame(garment_world, hands);
  }
  Status RenderView(const Camera& camera, const std::vector<Light>& lights,
                    const Materials& materials, ViewImages* out) override {
    return r_->Render(camera, lights, materials, out);
  }

 private:
  std::unique_ptr<GlRenderer> r_;
};

}  // namespace

std::unique_ptr<ViewRenderer> AsViewRenderer(std::unique_ptr<GlRenderer> renderer) {
  return std::make_unique<GlViewRenderer>(std::move(renderer));
}

}  // namespace vrg
