#version 330 core
// Every object of the scene: the garment (per-vertex NOCS and front weight), the table, and the
// hands' joint spheres (a unit sphere mesh placed per instance). Positions are world metres.
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 nocs_front;  // NOCS x, y, z and the front weight (garment only)
layout(location = 2) in vec4 sphere;      // instance: centre (world m) and radius (hands only)

uniform mat4 view_from_world;  // OpenGL camera (OpenCV's with y and z negated)
uniform mat4 clip_from_view;   // from the intrinsics, pixel centres as OpenCV's
uniform int is_sphere;

out vec3 world;
out float z_cv;  // depth along the optical axis (m), OpenCV's +z
out vec4 attributes;

void main() {
  vec3 p = is_sphere == 1 ? sphere.xyz + sphere.w * position : position;
  world = p;
  vec4 v = view_from_world * vec4(p, 1.0);
  z_cv = -v.z;
  attributes = nocs_front;
  gl_Position = clip_from_view * v;
}
