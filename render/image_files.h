// Per-view image files for inspection in other tools (`vrgarment render --format files`):
// depth in metres as a single float channel "Y" in OpenEXR (the luminance channel, which OpenCV,
// Blender and OpenEXR's tools all read as a grey image; OpenCV reads a lone "Z" channel as zeros)
// and as a 16-bit PNG in millimetres (0 = no hit or beyond 65.535 m), NOCS as half-float R, G, B in
// OpenEXR (ZIP, lossless), RGB as PNG, the mask as 8-bit grey PNG with the label values. EXR files
// carry K, cam_from_world, units and the depth convention as attributes. Files are written
// atomically.
#pragma once

#include <string>

#include "core/status.h"
#include "render/camera.h"
#include "render/embree_renderer.h"

namespace vrg {

inline constexpr const char* kDepthChannel = "Y";

Status WriteDepthExr(const std::string& path, const ViewImages& view, const Camera& camera);
Status WriteNocsExr(const std::string& path, const ViewImages& view);
Status WriteDepthPng(const std::string& path, const ViewImages& view);
// Reads back the depth channel ("Y", or "Z" in older files; tests, tools).
StatusOr<std::vector<float>> ReadDepthExr(const std::string& path, int* width, int* height);
Status WriteMaskPng(const std::string& path, const ViewImages& view);

}  // namespace vrg
