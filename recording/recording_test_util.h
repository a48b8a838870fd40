// Test helpers: a small synthetic garment and header, and frames with known content, so the
// container tests need neither the mesher nor the simulator.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "core/random.h"
#include "core/test_util.h"
#include "recording/record_format.h"
#include "recording/recording_header.h"

namespace vrg::testing {

// A flat n x n grid garment (front panel only), canonical frame, 1 cm spacing.
inline GarmentAsset GridGarment(int n) {
  GarmentAsset g;
  g.category = Category::kTop;
  g.source = "imported";
  g.canonical_box.min = {-0.31, -0.01, -0.01};
  g.canonical_box.max = {0.31, 0.01, 0.71};
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) {
      g.rest_positions.push_back(
          {0.01f * static_cast<float>(k), 0.f, 0.01f * static_cast<float>(i)});
      g.vertex_panel.push_back(Panel::kFront);
      g.vertex_region.push_back(Region::kTorso);
      g.twin.push_back(-1);
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    for (int k = 0; k + 1 < n; ++k) {
      const int a = i * n + k;
      g.faces.push_back({a, a + 1, a + n});
      g.faces.push_back({a + 1, a + n + 1, a + n});
    }
  }
  g.nocs = ComputeNocs(g.rest_positions, g.canonical_box);
  return g;
}

inline RecordingHeader TestHeader(int grid = 6) {
  RecordingHeader h;
  h.software_version = "test";
  h.git_hash = "unknown";
  h.build_type = "Test";
  h.compiler = "test";
  h.bullet_version = "3.24";
  h.episode_id = "folding_Top_000001";
  h.task = "folding";
  h.garment = GridGarment(grid);
  h.sim = DefaultClothSimOptions(Category::kTop);
  h.world_from_canonical.translation = {0, 0.6, 0};
  h.seed = 1;
  h.input_source = "scripted";
  h.pilot_id = "scripted";
  h.wall_clock_start = "2026-12-13T00:00:00Z";
  return h;
}

inline HandInput TestHand(HandSide side, Rng* rng, bool active) {
  HandInput h;
  h.active = active;
  h.time_ns = static_cast<int64_t>(rng->NextU64() >> 20);
  h.world_from_wrist.translation = {rng->Uniform(-1, 1), rng->Uniform(0, 2), rng->Uniform(-1, 1)};
  for (HandJointPose& j : h.joints) {
    j.world_from_joint.translation = {rng->Uniform(-1, 1), rng->Uniform(0, 2), rng->Uniform(-1, 1)};
    j.world_from_joint.rotation =
        Quatd::FromAxisAngle({rng->Uniform(-1, 1), 1, 0}, rng->Uniform(0, 3));
    j.radius_m = 0.01;
    j.position_valid = rng->Bernoulli(0.9);
    j.orientation_valid = rng->Bernoulli(0.8);
    j.tracked = rng->Bernoulli(0.7);
  }
  (void)side;
  return h;
}

// Frame `i` of a synthetic recording at 25 Hz.
inline FrameRecord TestFrame(const RecordingHeader& h, int i) {
  Rng rng(1000 + i);
  FrameRecord f;
  f.time_ns = 40'000'000LL * i;
  f.substep = 10 * i;
  for (const Vec3f& p : h.garment.rest_positions)
    f.positions.push_back({p.x, p.y + 0.6f + 0.001f * static_cast<float>(i), p.z});
  f.hands = {TestHand(HandSide::kLeft, &rng, true), TestHand(HandSide::kRight, &rng, i % 2 == 0)};
  f.headset.valid = true;
  f.headset.world_from_head.translation = {0, 1.6, 0.5};
  f.grip_vertex_ids = {std::vector<int32_t>{-1},
                       std::vector<int32_t>{3, 4, static_cast<int32_t>(i % 30)}};
  f.events_json = i % 5 == 0 ? R"([{"type":"grasp","hand":"right","vertex":3}])" : "[]";
  return f;
}

inline InputRecord TestInput(int i) {
  Rng rng(5000 + i);
  InputRecord in;
  in.substep = 10 * i;
  in.time_ns = 40'000'000LL * i;
  in.hands = {TestHand(HandSide::kLeft, &rng, true), TestHand(HandSide::kRight, &rng, true)};
  return in;
}

}  // namespace vrg::testing
