// What the viewer plays: a recording (every frame, re-rendered), or a group of a render store (its
// rendered frames, re-rendered or shown as stored). Both give the frames' garment, hands and
// grasps, the cameras (the rig as `render` draws it, or the store's own), and the lights.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "recording/record_format.h"
#include "render/camera.h"
#include "render/embree_renderer.h"
#include "render/render_config.h"
#include "sim/model/cloth_sim_options.h"
#include "sim/model/garment_asset.h"

namespace vrg {

class ViewSource {
 public:
  virtual ~ViewSource() = default;
  // FILE.vrgrec, STORE.zarr (with one render group) or STORE.zarr/GROUP. `rig` and `lights`
  // (names or files, as `render` takes them) give a recording's cameras and both kinds' lights.
  static StatusOr<std::unique_ptr<ViewSource>> Open(const std::string& path, const std::string& rig,
                                                    const std::string& lights);

  const std::string& name() const { return name_; }  // the episode
  int64_t frames() const { return frames_; }
  double frame_rate_hz() const { return rate_hz_; }
  const GarmentAsset& garment() const { return garment_; }
  const ClothSimOptions& sim() const { return sim_; }
  const std::vector<Camera>& cameras() const { return cameras_; }
  const std::vector<Light>& lights() const { return lights_; }
  const Materials& materials() const { return materials_; }
  // The phase each frame falls in, and the frames where one starts (empty when unknown).
  const std::vector<std::string>& phase_at() const { return phase_at_; }
  const std::vector<int64_t>& phase_starts() const { return phase_starts_; }
  // Notes for the user (how the source was read), one per line.
  const std::vector<std::string>& notes() const { return notes_; }

  virtual StatusOr<FrameRecord> ReadFrame(int64_t k) = 0;
  // A store's images of frame k through camera `view` as rendered; false for a recording.
  virtual bool has_images() const { return false; }
  virtual Status ReadImages(int64_t k, int view, ViewImages* out);

 protected:
  std::string name_;
  int64_t frames_ = 0;
  double rate_hz_ = 25;
  GarmentAsset garment_;
  ClothSimOptions sim_;
  std::vector<Camera> cameras_;
  std::vector<Light> lights_;
  Materials materials_;
  std::vector<std::string> phase_at_;
  std::vector<int64_t> phase_starts_;
  std::vector<std::string> notes_;
};

}  // namespace vrg
