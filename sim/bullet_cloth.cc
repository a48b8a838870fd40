#include "sim/bullet_cloth.h"

#include <BulletSoftBody/btDefaultSoftBodySolver.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include "sim/link_batches.h"

namespace vrg {

static_assert(sizeof(btScalar) == sizeof(float), "the batched link solve expects float Bullet");

std::string BulletVersion() {
  const int v = btGetVersion();
  return std::to_string(v / 100) + "." + std::to_string(v % 100);
}

namespace {

// Bullet's default soft-body solver with the position solve of one cloth replaced: the same
// sequence as btSoftBody::solveConstraints() (Bullet 3.24) for a body without clusters, anchors,
// velocity or drift iterations, but the links (ePSolver::Linear) are solved in node-disjoint
// batches of 8 (link_batches.h) instead of one at a time by PSolve_Links. Everything else (rigid
// contacts, the velocity update) is Bullet's own code or the same arithmetic.
class BatchedLinkSolver : public btDefaultSoftBodySolver {
 public:
  // Call once the cloth's links exist (after bending constraints and randomizeConstraints).
  void Attach(btSoftBody* cloth) {
    cloth_ = cloth;
    std::vector<std::array<int32_t, 2>> links(static_cast<size_t>(cloth->m_links.size()));
    const btSoftBody::Node* base = &cloth->m_nodes[0];
    for (int i = 0; i < cloth->m_links.size(); ++i) {
      links[i] = {static_cast<int32_t>(cloth->m_links[i].m_n[0] - base),
                  static_cast<int32_t>(cloth->m_links[i].m_n[1] - base)};
    }
    lane_link_ = BuildLinkBatchOrder(links, cloth->m_nodes.size()).link;
    lanes_.Reset(lane_link_.size());
    for (size_t i = 0; i < lane_link_.size(); ++i) {
      if (lane_link_[i] < 0) continue;
      btSoftBody::Link& l = cloth->m_links[lane_link_[i]];
      lanes_.a[i] = &l.m_n[0]->m_x[0];
      lanes_.b[i] = &l.m_n[1]->m_x[0];
    }
    constants_stale_ = true;
  }
  // Node masses changed: Bullet recomputes the links' m_c0 in its next predictMotion, and the
  // lanes copy them at the next solve.
  void MassesChanged() { constants_stale_ = true; }

  void solveConstraints(btScalar /*solverdt*/) override {
    for (int i = 0; i < m_softBodySet.size(); ++i) {
      btSoftBody* sb = m_softBodySet[i];
      if (!sb->isActive()) continue;
      if (sb == cloth_) {
        Solve(sb);
      } else {
        sb->solveConstraints();
      }
    }
  }

 private:
  void Solve(btSoftBody* sb) {
    if (constants_stale_) {
      for (size_t i = 0; i < lane_link_.size(); ++i) {
        if (lane_link_[i] < 0) continue;
        const btSoftBody::Link& l = sb->m_links[lane_link_[i]];
        lanes_.c0[i] = l.m_c0;
        lanes_.c1[i] = l.m_c1;
        lanes_.ima[i] = l.m_n[0]->m_im;
        lanes_.imb[i] = l.m_n[1]->m_im;
      }
      constants_stale_ = false;
    }
    // Bullet also prepares m_c2 and m_c3 of every link here; only its velocity solve reads them,
    // and viterations is 0.
    const btSoftBody::Config& cfg = sb->m_cfg;
    for (int it = 0; it < cfg.piterations; ++it) {
      const btScalar ti = it / static_cast<btScalar>(cfg.piterations);
      for (int s = 0; s < cfg.m_psequence.size(); ++s) {
        if (cfg.m_psequence[s] == btSoftBody::ePSolver::Linear) {
          SolveLinkLanes(lanes_);
        } else {
          btSoftBody::getSolver(cfg.m_psequence[s])(sb, 1, ti);
        }
      }
    }
    const btScalar vc = sb->m_sst.isdt * (1 - cfg.kDP);
    for (int i = 0; i < sb->m_nodes.size(); ++i) {
      btSoftBody::Node& n = sb->m_nodes[i];
      n.m_v = (n.m_x - n.m_q) * vc;
      n.m_f = btVector3(0, 0, 0);
    }
  }

  btSoftBody* cloth_ = nullptr;
  std::vector<int32_t> lane_link_;
  LinkLanes lanes_;
  bool constants_stale_ = true;
};

}  // namespace

struct BulletCloth::Impl {
  BatchedLinkSolver link_solver;  // outlives `world`, which points at it
  btSoftBodyRigidBodyCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  std::unique_ptr<btSoftRigidDynamicsWorld> world;
  std::unique_ptr<btBoxShape> table_shape;
  std::unique_ptr<btDefaultMotionState> table_motion;
  std::unique_ptr<btRigidBody> table;
  btSoftBody* cloth = nullptr;  // owned through `owned_cloth`
  std::unique_ptr<btSoftBody> owned_cloth;
  int structural_links = 0;

  ~Impl() {
    if (world && cloth) world->removeSoftBody(cloth);
    if (world && table) world->removeRigidBody(table.get());
  }
};

BulletCloth::BulletCloth(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BulletCloth::~BulletCloth() = default;

std::unique_ptr<BulletCloth> BulletCloth::Create(const std::vector<Vec3d>& positions,
                                                 const std::vector<std::array<int32_t, 3>>& faces,
                                                 const ClothSimOptions& o) {
  auto m = std::make_unique<Impl>();
  m->world = std::make_unique<btSoftRigidDynamicsWorld>(
      &m->dispatcher, &m->broadphase, &m->solver, &m->config,
      o.batched_links ? &m->link_solver : nullptr);
  const btVector3 gravity(0, static_cast<btScalar>(-o.gravity_mps2), 0);
  m->world->setGravity(gravity);
  btSoftBodyWorldInfo& info = m->world->getWorldInfo();
  info.m_gravity = gravity;
  info.air_density = 1.2f;
  info.water_density = 0;
  info.m_sparsesdf.Initialize();

  // Table: a thick static box whose top face is at table_top_m.
  m->table_shape = std::make_unique<btBoxShape>(btVector3(
      static_cast<btScalar>(o.table_size_x_m / 2), static_cast<btScalar>(o.table_thickness_m / 2),
      static_cast<btScalar>(o.table_size_z_m / 2)));
  m->table_shape->setMargin(0.002f);
  btTransform t;
  t.setIdentity();
  t.setOrigin(btVector3(0, static_cast<btScalar>(o.table_top_m - o.table_thickness_m / 2), 0));
  m->table_motion = std::make_unique<btDefaultMotionState>(t);
  btRigidBody::btRigidBodyConstructionInfo ci(0, m->table_motion.get(), m->table_shape.get());
  ci.m_friction = static_cast<btScalar>(o.table_friction);
  m->table = std::make_unique<btRigidBody>(ci);
  m->world->addRigidBody(m->table.get());

  // Garment: one node per vertex, one link per edge, one face per triangle.
  std::vector<btScalar> xyz;
  xyz.reserve(3 * positions.size());
  for (const Vec3d& p : positions) {
    xyz.push_back(static_cast<btScalar>(p.x));
    xyz.push_back(static_cast<btScalar>(p.y));
    xyz.push_back(static_cast<btScalar>(p.z));
  }
  std::vector<int> tris;
  tris.reserve(3 * faces.size());
  for (const auto& f : faces) tris.insert(tris.end(), f.begin(), f.end());
  btSoftBody* cloth = btSoftBodyHelpers::CreateFromTriMesh(info, xyz.data(), tris.data(),
                                                           static_cast<int>(faces.size()),
                                                           /*randomizeConstraints=*/false);
  m->owned_cloth.reset(cloth);
  m->cloth = cloth;
  m->structural_links = cloth->m_links.size();

  btSoftBody::Config& c = cloth->m_cfg;
  c.piterations = o.position_iterations;
  c.viterations = 0;
  c.kDP = static_cast<btScalar>(o.damping);
  c.kDF = static_cast<btScalar>(o.friction);
  c.kKHR = 1;  // hardness against static/kinematic rigids (the default 0.1 lets cloth sink)
  c.kCHR = 1;
  c.kDG = static_cast<btScalar>(o.drag);
  c.kLF = static_cast<btScalar>(o.lift);
  c.aeromodel = btSoftBody::eAeroModel::V_TwoSidedLiftDrag;
  c.collisions = btSoftBody::fCollision::SDF_RS;
  cloth->getCollisionShape()->setMargin(static_cast<btScalar>(o.collision_margin_m));
  cloth->m_materials[0]->m_kLST = static_cast<btScalar>(o.stretch_stiffness);
  btSoftBody::Material* bend = cloth->appendMaterial();
  bend->m_kLST = static_cast<btScalar>(o.bend_stiffness);
  cloth->generateBendingConstraints(2, bend);
  cloth->randomizeConstraints();  // fixed internal seed: deterministic
  cloth->setTotalMass(static_cast<btScalar>(o.total_mass_kg), /*fromfaces=*/true);
  // The batched solve leaves out the parts of Bullet's solveConstraints() that this cloth does not
  // use: clusters and anchors (none are made), velocity and drift iterations (both 0).
  m->world->addSoftBody(cloth);
  if (o.batched_links) m->link_solver.Attach(cloth);
  return std::unique_ptr<BulletCloth>(new BulletCloth(std::move(m)));
}

int BulletCloth::num_nodes() const { return impl_->cloth->m_nodes.size(); }
int BulletCloth::num_structural_links() const { return impl_->structural_links; }
int BulletCloth::num_links() const { return impl_->cloth->m_links.size(); }

std::vector<double> BulletCloth::NodeMasses() const {
  std::vector<double> m(static_cast<size_t>(num_nodes()));
  for (int i = 0; i < num_nodes(); ++i) m[i] = impl_->cloth->getMass(i);
  return m;
}

void BulletCloth::GetState(Vec3d* x, Vec3d* v) const {
  const btSoftBody::tNodeArray& nodes = impl_->cloth->m_nodes;
  for (int i = 0; i < nodes.size(); ++i) {
    x[i] = {nodes[i].m_x.x(), nodes[i].m_x.y(), nodes[i].m_x.z()};
    v[i] = {nodes[i].m_v.x(), nodes[i].m_v.y(), nodes[i].m_v.z()};
  }
}

void BulletCloth::SetState(const Vec3d* x, const Vec3d* v) {
  btSoftBody::tNodeArray& nodes = impl_->cloth->m_nodes;
  for (int i = 0; i < nodes.size(); ++i) {
    nodes[i].m_x.setValue(static_cast<btScalar>(x[i].x), static_cast<btScalar>(x[i].y),
                          static_cast<btScalar>(x[i].z));
    nodes[i].m_v.setValue(static_cast<btScalar>(v[i].x), static_cast<btScalar>(v[i].y),
                          static_cast<btScalar>(v[i].z));
  }
}

void BulletCloth::SetNodeMass(int node, double mass_kg) {
  impl_->cloth->setMass(node, static_cast<btScalar>(mass_kg));
  impl_->link_solver.MassesChanged();
}

void BulletCloth::Step(double dt) {
  // maxSubSteps = 0: exactly one internal step of dt (no accumulator, no interpolation).
  impl_->world->stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
}

}  // namespace vrg
