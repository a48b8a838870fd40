// Per-view image files for inspection in other tools (`vrgarment render --format files`):
// depth as a single float channel "Z" in OpenEXR (the standard name; OpenCV >= 4.5.3 reads it with
// IMREAD_ANYDEPTH), NOCS as half-float R, G, B in OpenEXR (ZIP, lossless), RGB as PNG, the mask
// as 8-bit grey PNG with the label values. EXR files carry K, cam_from_world, units and the depth
// convention as attributes. Files are written atomically.
#pragma once

#include <string>

#include "core/status.h"
#include "render/camera.h"
#include "render/embree_renderer.h"

namespace vrg {

Status WriteDepthExr(const std::string& path, const ViewImages& view, const Camera& camera);
Status WriteNocsExr(const std::string& path, const ViewImages& view);
// Reads back the "Z" channel (tests, tools).
StatusOr<std::vector<float>> ReadDepthExr(const std::string& path, int* width, int* height);
Status WriteMaskPng(const std::string& path, const ViewImages& view);

}  // namespace vrg
