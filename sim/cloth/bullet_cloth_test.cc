// The Bullet world's table contacts: ours from Bullet's sampled distance field must be Bullet's bit
// for bit; the exact ones must move a sheet as Bullet's do where its field is exact (above the
// table, away from its edges), and at the edge keep the sheet out of the box.
#include "sim/cloth/bullet_cloth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace vrg {
namespace {

struct Sheet {
  std::vector<Vec3d> x;
  std::vector<std::array<int32_t, 3>> faces;
};

// An n x n grid of `size` m square in the x-z plane, centred on (cx, y, 0).
Sheet MakeSheet(int n, double size, double cx, double y) {
  Sheet s;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      s.x.push_back({cx + size * (i / (n - 1.0) - 0.5), y, size * (j / (n - 1.0) - 0.5)});
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const int32_t a = i * n + j, b = a + 1, c = a + n, d = c + 1;
      s.faces.push_back({a, c, b});
      s.faces.push_back({b, c, d});
    }
  }
  return s;
}

// Runs `seconds` from `sheet` with every node starting at velocity `v0` and the `pinned` nodes
// held (inverse mass 0); returns the positions.
std::vector<Vec3d> Simulate(const Sheet& sheet, const ClothSimOptions& o, const Vec3d& v0,
                            double seconds, const std::vector<int>& pinned = {}) {
  auto cloth = BulletCloth::Create(sheet.x, sheet.faces, o);
  std::vector<Vec3d> x = sheet.x, v(x.size(), v0);
  for (int i : pinned) cloth->SetNodeMass(i, 0);
  cloth->SetState(x.data(), v.data());
  const int steps = static_cast<int>(std::lround(seconds / o.substep_s));
  for (int i = 0; i < steps; ++i) cloth->Step(o.substep_s);
  cloth->GetState(x.data(), v.data());
  return x;
}

ClothSimOptions Options(bool exact) {
  ClothSimOptions o;
  o.exact_table_contacts = exact;
  o.total_mass_kg = 0.05;
  return o;
}

TEST(BulletClothTest, OurTableContactsFromBulletsFieldAreBulletsBitForBit) {
  // A sheet dropped from 3 cm across the table's +x edge while sliding towards it, one corner
  // pinned: nodes land, slide, drape over the edge and one never touches.
  const ClothSimOptions o = Options(false);
  const Sheet sheet = MakeSheet(14, 0.4, o.table_size_x_m / 2 - 0.1, o.table_top_m + 0.03);
  ClothSimOptions bullet = o;
  bullet.own_table_contacts = false;
  for (bool batched : {true, false}) {
    SCOPED_TRACE(batched);
    ClothSimOptions ours = o, theirs = bullet;
    ours.batched_links = theirs.batched_links = batched;
    const std::vector<Vec3d> a = Simulate(sheet, ours, {0.3, 0, 0.1}, 1.0, {0});
    const std::vector<Vec3d> b = Simulate(sheet, theirs, {0.3, 0, 0.1}, 1.0, {0});
    ASSERT_EQ(a.size(), b.size());
    double min_y = INFINITY;
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].x, b[i].x) << i;
      ASSERT_EQ(a[i].y, b[i].y) << i;
      ASSERT_EQ(a[i].z, b[i].z) << i;
      min_y = std::min(min_y, a[i].y);
    }
    EXPECT_LT(min_y, o.table_top_m - 0.05) << "part of the sheet hangs over the edge";
  }
}

TEST(BulletClothTest, ExactTableContactsSlideAndStopASheetAsBulletsOwnDo) {
  // A sheet 1 mm above the contact shell (the table top plus the collision margin), sliding at
  // 0.6 m/s: it lands, slides and stops by friction, with either contact detection.
  const ClothSimOptions o = Options(true);
  const double shell = o.table_top_m + o.collision_margin_m;
  const Sheet sheet = MakeSheet(12, 0.3, -0.2, shell + 0.001);
  const Vec3d v0(0.6, 0, 0);
  // In the air the two are the same code: bit for bit.
  const std::vector<Vec3d> air_a = Simulate(sheet, Options(true), v0, 2 * o.substep_s);
  const std::vector<Vec3d> air_b = Simulate(sheet, Options(false), v0, 2 * o.substep_s);
  ASSERT_EQ(air_a.size(), air_b.size());
  for (size_t i = 0; i < air_a.size(); ++i) {
    ASSERT_EQ(air_a[i].x, air_b[i].x);
    ASSERT_EQ(air_a[i].y, air_b[i].y);
  }
  std::array<double, 2> travel_at_friction[2];
  for (int f = 0; f < 2; ++f) {
    const double friction = f == 0 ? 0.8 : 0.2;
    SCOPED_TRACE(friction);
    for (int exact = 0; exact < 2; ++exact) {
      ClothSimOptions opt = Options(exact == 1);
      opt.table_friction = friction;
      const std::vector<Vec3d> x = Simulate(sheet, opt, v0, 1.0);
      double travel = 0;
      std::vector<double> h;
      for (size_t i = 0; i < x.size(); ++i) {
        travel += (x[i].x - sheet.x[i].x) / static_cast<double>(x.size());
        h.push_back(x[i].y - o.table_top_m);
      }
      travel_at_friction[f][exact] = travel;
      // At rest on the shell, not in the table (resting nodes bounce up to ~2 mm off it).
      std::sort(h.begin(), h.end());
      EXPECT_GT(h.front(), 0.9 * o.collision_margin_m) << "exact " << exact;
      EXPECT_NEAR(h[h.size() / 2], o.collision_margin_m, 1e-3) << "exact " << exact;
      EXPECT_LT(h.back(), 1.5 * o.collision_margin_m) << "exact " << exact;
    }
    // The same contact rule on the same plane. Where a bouncing node touches down differs by a
    // substep now and then (Bullet's sampled surface is ~3 um lower), so the slides agree only
    // to 5-15 %.
    EXPECT_NEAR(travel_at_friction[f][1], travel_at_friction[f][0], 0.2 * travel_at_friction[f][0]);
  }
  // Friction sets the slide, so the comparison above can fail.
  EXPECT_GT(travel_at_friction[1][1], 1.5 * travel_at_friction[0][1]);
}

TEST(BulletClothTest, ExactTableContactsKeepASheetHangingOverTheEdgeOutOfTheTable) {
  // A sheet lying half over the table's +x edge drapes over it. Every node must stay outside the
  // box by the margin, less a little for the iterations' give.
  const ClothSimOptions o = Options(true);
  const double edge_x = o.table_size_x_m / 2;
  const Sheet sheet = MakeSheet(16, 0.4, edge_x, o.table_top_m + 0.01);
  const std::vector<Vec3d> x = Simulate(sheet, o, {0, 0, 0}, 1.5);
  const Vec3d half(o.table_size_x_m / 2, o.table_thickness_m / 2, o.table_size_z_m / 2);
  const Vec3d centre(0, o.table_top_m - half.y, 0);
  double min_distance = INFINITY, min_y = INFINITY;
  int on_top = 0;
  for (const Vec3d& p : x) {
    on_top += p.x < edge_x - 0.02 && p.y < o.table_top_m + 0.02;
    const Vec3d d = p - centre;
    const double qx = std::abs(d.x) - half.x, qy = std::abs(d.y) - half.y,
                 qz = std::abs(d.z) - half.z;
    const double outside =
        std::sqrt(std::pow(std::max(qx, 0.0), 2) + std::pow(std::max(qy, 0.0), 2) +
                  std::pow(std::max(qz, 0.0), 2));
    min_distance = std::min(min_distance, outside + std::min(std::max({qx, qy, qz}), 0.0));
    min_y = std::min(min_y, p.y);
  }
  EXPECT_LT(min_y, o.table_top_m - 0.1) << "the free half hangs down over the edge";
  EXPECT_GT(on_top, 20) << "the other half still lies on the table";
  EXPECT_GT(min_distance, 0.5 * o.collision_margin_m);
}

}  // namespace
}  // namespace vrg
