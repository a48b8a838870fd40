// A recording as an animated glTF 2.0 binary (`vrgarment export gltf`), for Blender, three.js,
// assimp and any other viewer: the garment as one mesh whose morph targets are the frames (target
// k = frame k's positions minus frame 0's; the "weights" animation switches from one to the next,
// interpolating linearly in between), coloured by panel (COLOR_0: front green, back orange), and
// each hand's 26 joints as small spheres animated in translation, rotation and scale (0 while the
// hand has no data). World frame of the recording: metres, y-up, as glTF's. Seconds from the
// first frame. The mesh's extras say which episode and frames it holds.
#pragma once

#include <string>

#include "core/status.h"

namespace vrg {

struct EpisodeGltfOptions {
  double fps = 10;        // frames exported per second of recording; (0, 240]
  bool hands = true;      // the joints' spheres
  int max_frames = 2000;  // more morph targets than this is an error (viewers slow down)
  Status Check() const;
};

struct EpisodeGltfReport {
  int64_t frames = 0, vertices = 0, hand_nodes = 0;
  double duration_s = 0;
  uint64_t bytes = 0;
};

StatusOr<EpisodeGltfReport> ExportEpisodeGltf(const std::string& recording_path,
                                              const std::string& out_path,
                                              const EpisodeGltfOptions& options);

}  // namespace vrg
