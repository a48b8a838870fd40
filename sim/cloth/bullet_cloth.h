// The Bullet 3.24 classic soft-body world (btSoftRigidDynamicsWorld) with one garment and the
// table. The only file that includes Bullet is bullet_cloth.cc; the rest of the simulator works on
// plain arrays copied in and out each substep.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/vec.h"
#include "sim/model/cloth_sim_options.h"

namespace vrg {

// The Bullet version linked in, e.g. "3.24" (recordings store it).
std::string BulletVersion();

class BulletCloth {
 public:
  // `positions` are world-frame node positions (m), `faces` the triangles; node i is vertex i.
  static std::unique_ptr<BulletCloth> Create(const std::vector<Vec3d>& positions,
                                             const std::vector<std::array<int32_t, 3>>& faces,
                                             const ClothSimOptions& options);
  ~BulletCloth();
  BulletCloth(const BulletCloth&) = delete;
  BulletCloth& operator=(const BulletCloth&) = delete;

  int num_nodes() const;
  // Node masses as Bullet distributed them (kg).
  std::vector<double> NodeMasses() const;
  // Links Bullet created: structural (one per mesh edge) and bending (graph distance 2).
  int num_structural_links() const;
  int num_links() const;

  void GetState(Vec3d* positions, Vec3d* velocities) const;
  void SetState(const Vec3d* positions, const Vec3d* velocities);
  // Pins a node (inverse mass 0: constraints cannot move it; its velocity drives it) or restores
  // its mass.
  void SetNodeMass(int node, double mass_kg);

  // One Bullet step of `dt` seconds.
  void Step(double dt);

 private:
  struct Impl;
  explicit BulletCloth(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace vrg
