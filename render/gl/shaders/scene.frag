#version 330 core
// Depth, label, NOCS and two-sided Lambert shading as the Embree backend computes them: the
// geometric normal turned towards the camera, ambient plus directional and point lights (no
// shadows), linear colour clamped to [0, 1], then sRGB.
in vec3 world;
in float z_cv;
in vec4 attributes;

uniform uint label;  // 1 garment, 2 table, 3 left hand, 4 right hand
uniform vec3 eye;    // camera centre (world m)
uniform vec3 albedo_front, albedo_back, albedo;  // garment: front and back; others: albedo
uniform vec3 ambient;
uniform int light_count;
uniform vec4 light_vector[8];  // xyz: direction towards the light, w = 0; or position, w = 1
uniform vec3 light_color[8];

layout(location = 0) out vec4 color;
layout(location = 1) out float depth;
layout(location = 2) out vec4 nocs;
layout(location = 3) out uint mask;

float Srgb(float c) {
  return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

void main() {
  vec3 n = normalize(cross(dFdx(world), dFdy(world)));
  if (dot(n, world - eye) > 0.0) n = -n;
  vec3 light = ambient;
  for (int i = 0; i < light_count; ++i) {
    vec3 to_light = light_vector[i].xyz;
    float falloff = 1.0;
    if (light_vector[i].w > 0.5) {
      vec3 d = light_vector[i].xyz - world;
      float dist = length(d);
      to_light = d / max(dist, 1e-9);
      falloff = 1.0 / max(dist * dist, 1e-4);
    }
    light += max(dot(n, to_light), 0.0) * falloff * light_color[i];
  }
  vec3 a = label == 1u ? albedo_front * attributes.w + albedo_back * (1.0 - attributes.w) : albedo;
  vec3 linear = clamp(a * light, 0.0, 1.0);
  color = vec4(Srgb(linear.r), Srgb(linear.g), Srgb(linear.b), 1.0);
  depth = z_cv;
  nocs = vec4(attributes.xyz, 1.0);
  mask = label;
}
