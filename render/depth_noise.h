// Depth-sensor noise, applied to a view's clean z-depth after rendering (seeded per video, frame
// and view, so any frame is reproduced alone). The clean depth stays what it is; the noisy copy is
// what the fused point cloud is made from.
//
// kinect: a structured-light sensor after the Kinect v1 studies of Khoshelham & Elberink (2012)
//   and Nguyen, Izadi & Lovell (2012): lateral noise (each pixel takes the depth of a pixel offset
//   by N(0, 0.8 px) per axis), axial noise sigma(z) = 1.2 mm + 1.9 mm * (z - 0.4 m)^2 / m^2,
//   disparity quantisation in 1/8 pixel with baseline x focal length 0.075 m x 580 px, and
//   dropout at depth edges (half of the pixels whose 4-neighbours differ by more than 3 % of z or
//   see nothing); valid from 0.5 to 4.5 m.
// l515: a LiDAR time-of-flight sensor after the RealSense L515's datasheet figures: axial noise
//   sigma(z) = 1.5 mm + 1.0 mm * z / m (2.5 mm at 1 m), mixed ("flying") pixels at depth edges
//   (half of them take a depth uniformly between the two surfaces; next to nothing they drop),
//   quantisation to 0.25 mm; valid from 0.25 to 9 m.
// A depth of 0 means no return, as in the clean depth.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "core/status.h"
#include "render/embree_renderer.h"

namespace vrg {

enum class DepthNoise { kNone, kKinect, kL515 };
const char* DepthNoiseName(DepthNoise model);  // "none", "kinect", "l515"
std::optional<DepthNoise> ParseDepthNoise(const std::string& name);

struct DepthNoiseOptions {
  DepthNoise model = DepthNoise::kNone;
  uint64_t seed = 0;  // with the video, frame and view
};

// The axial standard deviation of `model` at depth z (m).
double DepthNoiseSigmaM(DepthNoise model, double z_m);

// `noisy` (resized to the view's) from the view's clean depth; `key` is the (video, frame, view)
// key the noise is drawn with.
void ApplyDepthNoise(const DepthNoiseOptions& options, const ViewImages& view, uint64_t key,
                     ImageBuffer<float>* noisy);

}  // namespace vrg
