#include "sim/cloth/bullet_cloth.h"

#include <BulletSoftBody/btDefaultSoftBodySolver.h>
#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyInternals.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

#include "sim/cloth/link_batches.h"

namespace vrg {

static_assert(sizeof(btScalar) == sizeof(float), "the batched link solve expects float Bullet");

std::string BulletVersion() {
  const int v = btGetVersion();
  return std::to_string(v / 100) + "." + std::to_string(v % 100);
}

namespace {

// Bullet's default soft-body solver with parts of one cloth's step replaced; everything else (the
// aerodynamic forces, the integration, the velocity update) is Bullet 3.24's own code or the same
// arithmetic in the same order.
// - Batched links (`batched_links`): the links (ePSolver::Linear) are solved in node-disjoint
//   batches of 16 (link_batches.h) instead of one at a time by PSolve_Links.
// - Our table contacts (`own_table_contacts`): the table is not in Bullet's world. Each substep,
//   after the prediction, every node gets the contact that Bullet's CollideSDF_RS::DoNode would
//   give it (Bullet's own sampled distance field of the box, evaluated by the same inline code),
//   and the position iterations solve them with PSolve_RContacts' arithmetic. Bullet finds those
//   nodes through a tree of node boxes that it refits every substep and builds an RContact (three
//   multibody Jacobian records) per contact; without both the results are the same bit for bit,
//   since each contact moves only its own node (order does not matter) and a node the tree query
//   would skip lies farther than the margin from the box. The prediction is
//   btSoftBody::predictMotion less that tree.
// - Exact table contacts (`exact_table_contacts`, with our contacts): the box's exact signed
//   distance instead of the sampled field.
class ClothSolver : public btDefaultSoftBodySolver {
 public:
  // Our table contacts against `table` (a static box, not in the world), exact or from Bullet's
  // sampled distance field.
  void SetTable(const btRigidBody* table, bool exact) {
    own_table_ = true;
    exact_table_ = exact;
    table_ = table;
    const btBoxShape* box = static_cast<const btBoxShape*>(table->getCollisionShape());
    table_half_ = box->getHalfExtentsWithMargin();
  }

  // Call once the cloth's links exist (after bending constraints and randomizeConstraints), and
  // after SetTable if the table contacts are ours.
  void Attach(btSoftBody* cloth, bool batched_links) {
    cloth_ = cloth;
    batched_ = batched_links;
    contacts_.assign(static_cast<size_t>(own_table_ ? cloth->m_nodes.size() : 0), TableContact{});
    if (!batched_) return;  // Bullet's PSolve_Links: no lanes
    std::vector<std::array<int32_t, 2>> links(static_cast<size_t>(cloth->m_links.size()));
    const btSoftBody::Node* base = &cloth->m_nodes[0];
    for (int i = 0; i < cloth->m_links.size(); ++i) {
      links[i] = {static_cast<int32_t>(cloth->m_links[i].m_n[0] - base),
                  static_cast<int32_t>(cloth->m_links[i].m_n[1] - base)};
    }
    lane_link_ = BuildLinkBatchOrder(links, cloth->m_nodes.size()).link;
    lanes_.Reset(lane_link_.size());
    // With our table contacts every position update of the solve is ours, so it can run on the
    // positions packed 16 bytes apart instead of in Bullet's 256-byte nodes (a sweep ~17 % faster,
    // docs/BENCHMARKS.md); the cloth has no anchors or soft contacts for Bullet's steps to move.
    packed_ = batched_ && own_table_;
    x_.assign(packed_ ? static_cast<size_t>(cloth->m_nodes.size()) : 0, btVector3(0, 0, 0));
    for (size_t i = 0; i < lane_link_.size(); ++i) {
      if (lane_link_[i] < 0) continue;
      btSoftBody::Link& l = cloth->m_links[lane_link_[i]];
      btVector3& a = packed_ ? x_[l.m_n[0] - base] : l.m_n[0]->m_x;
      btVector3& b = packed_ ? x_[l.m_n[1] - base] : l.m_n[1]->m_x;
      lanes_.a[i] = &a[0];
      lanes_.b[i] = &b[0];
    }
    constants_stale_ = true;
  }
  // Node masses changed: Bullet recomputes the links' m_c0 in its next predictMotion, and the
  // lanes copy them at the next solve.
  void MassesChanged() { constants_stale_ = true; }

  void predictMotion(btScalar dt) override {
    for (int i = 0; i < m_softBodySet.size(); ++i) {
      btSoftBody* sb = m_softBodySet[i];
      if (!sb->isActive()) continue;
      if (sb == cloth_ && own_table_) {
        PredictMotion(sb, dt);
      } else {
        sb->predictMotion(dt);
      }
    }
  }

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
    if (own_table_) DetectTableContacts(sb);
    btSoftBody::tNodeArray& nodes = sb->m_nodes;
    if (packed_) {
      for (int i = 0; i < nodes.size(); ++i) x_[i] = nodes[i].m_x;
    }
    const btSoftBody::Config& cfg = sb->m_cfg;
    for (int it = 0; it < cfg.piterations; ++it) {
      const btScalar ti = it / static_cast<btScalar>(cfg.piterations);
      for (int s = 0; s < cfg.m_psequence.size(); ++s) {
        const btSoftBody::ePSolver::_ step = cfg.m_psequence[s];
        if (step == btSoftBody::ePSolver::Linear && batched_) {
          SolveLinkLanes(lanes_);
        } else if (step == btSoftBody::ePSolver::RContacts && own_table_) {
          SolveTableContacts(sb);
        } else if (!packed_) {
          btSoftBody::getSolver(step)(sb, 1, ti);
        }
      }
    }
    if (packed_) {
      for (int i = 0; i < nodes.size(); ++i) nodes[i].m_x = x_[i];
    }
    const btScalar vc = sb->m_sst.isdt * (1 - cfg.kDP);
    for (int i = 0; i < sb->m_nodes.size(); ++i) {
      btSoftBody::Node& n = sb->m_nodes[i];
      n.m_v = (n.m_x - n.m_q) * vc;
      n.m_f = btVector3(0, 0, 0);
    }
  }

  // btSoftBody::predictMotion (Bullet 3.24) for this cloth: no clusters, pose or face tree.
  static void PredictMotion(btSoftBody* sb, btScalar dt) {
    if (sb->m_bUpdateRtCst) {
      sb->m_bUpdateRtCst = false;
      sb->updateConstants();
      sb->m_fdbvt.clear();
    }
    btSoftBody::SolverState& st = sb->m_sst;
    st.sdt = dt * sb->m_cfg.timescale;
    st.isdt = 1 / st.sdt;
    st.velmrg = st.sdt * 3;
    st.radmrg = sb->getCollisionShape()->getMargin();
    st.updmrg = st.radmrg * static_cast<btScalar>(0.25);
    sb->addVelocity(sb->m_worldInfo->m_gravity * st.sdt);
    sb->applyForces();
    const btScalar clamp = sb->m_worldInfo->m_maxDisplacement / st.sdt;
    for (int i = 0; i < sb->m_nodes.size(); ++i) {
      btSoftBody::Node& n = sb->m_nodes[i];
      n.m_q = n.m_x;
      btVector3 dv = n.m_f * n.m_im * st.sdt;
      for (int c = 0; c < 3; ++c) {
        if (dv[c] > clamp) dv[c] = clamp;
        if (dv[c] < -clamp) dv[c] = -clamp;
      }
      n.m_v += dv;
      n.m_x += n.m_v * st.sdt;
      n.m_f = btVector3(0, 0, 0);
    }
    // No table in the world: no bounds, node tree or Bullet contacts to update.
  }

  // Each node's contact with the table, as btSoftColliders::CollideSDF_RS::DoNode makes it: a node
  // with mass within the cloth's collision margin of the box (by Bullet's sampled field, or
  // exactly) gets the box's outward normal, the plane offset, the impulse matrix (c0), ima * dt
  // (c2) and the friction factor (c3: 0 inside the static cone, else 1 - friction).
  void DetectTableContacts(btSoftBody* sb) {
    num_contacts_ = 0;
    const btScalar margin = sb->getCollisionShape()->getMargin();
    const btCollisionShape* shape = table_->getCollisionShape();
    const btTransform& wtr = table_->getWorldTransform();
    const btScalar fc = sb->m_cfg.kDF * table_->getFriction();
    const btScalar imb = table_->getInvMass();
    const btMatrix3x3& iwi = table_->getInvInertiaTensorWorld();
    for (int i = 0; i < sb->m_nodes.size(); ++i) {
      const btSoftBody::Node& n = sb->m_nodes[i];
      // A pinned node takes no contact; a non-finite one is not in Bullet's tree query either.
      if (n.m_battach || !(n.m_im + imb > 0) || !std::isfinite(n.m_x.x() + n.m_x.y() + n.m_x.z())) {
        continue;
      }
      const btVector3 local = wtr.invXform(n.m_x);
      btVector3 nrm;
      btScalar dst = ExactDistance(local, &nrm) - margin;
      if (!exact_table_) {
        // Between its samples Bullet's field is at least the distance of the (convex) box, and
        // its samples were within 3 um of it where we compared (folding Skirts): a node farther
        // than the margin + 1 mm gets no contact from it. Only the rest are looked up: about half
        // of a garment lying flat (its top layer lies 8 mm higher), none of one held in the air.
        if (dst > static_cast<btScalar>(1e-3)) continue;
        dst = sb->m_worldInfo->m_sparsesdf.Evaluate(local, shape, nrm, margin);
      }
      if (!(dst < 0)) continue;
      TableContact& c = contacts_[num_contacts_++];
      c.node = i;
      c.normal = wtr.getBasis() * nrm;
      c.offset = -btDot(c.normal, n.m_x - c.normal * dst);
      const btVector3 ra = n.m_x - wtr.getOrigin();
      const btVector3 va = table_->getVelocityInLocalPoint(ra) * sb->m_sst.sdt;
      const btVector3 vr = (n.m_x - n.m_q) - va;
      const btScalar dn = btDot(vr, c.normal);
      const btVector3 fv = vr - c.normal * dn;
      c.c0 = ImpulseMatrix(sb->m_sst.sdt, n.m_im, imb, iwi, ra);
      c.c1 = ra;
      c.c2 = n.m_im * sb->m_sst.sdt;
      c.c3 = fv.length2() < (dn * fc * dn * fc) ? 0 : 1 - fc;
    }
  }

  // The signed distance from `p` (table frame) to the box and its outward normal.
  btScalar ExactDistance(const btVector3& p, btVector3* nrm) const {
    btScalar q[3];
    for (int k = 0; k < 3; ++k) q[k] = btFabs(p[k]) - table_half_[k];
    *nrm = btVector3(0, 0, 0);
    if (q[0] > 0 || q[1] > 0 || q[2] > 0) {  // outside: towards the closest point
      btVector3 out(0, 0, 0);
      for (int k = 0; k < 3; ++k) {
        if (q[k] > 0) out[k] = p[k] >= 0 ? q[k] : -q[k];
      }
      const btScalar d = out.length();
      *nrm = out / d;
      return d;
    }
    const int k = q[0] >= q[1] ? (q[0] >= q[2] ? 0 : 2) : (q[1] >= q[2] ? 1 : 2);  // nearest face
    (*nrm)[k] = p[k] >= 0 ? 1 : -1;
    return q[k];
  }

  // One position iteration over the table contacts: PSolve_RContacts (kst 1). A node moving into
  // the table loses its normal motion and the friction's share of its tangential motion since the
  // prediction, and is pushed out by its penetration (times kKHR).
  void SolveTableContacts(btSoftBody* sb) {
    const btScalar dt = sb->m_sst.sdt;
    const btScalar mrg = sb->getCollisionShape()->getMargin();
    const btScalar hardness = sb->m_cfg.kKHR;
    for (size_t k = 0; k < num_contacts_; ++k) {
      const TableContact& c = contacts_[k];
      btSoftBody::Node& n = sb->m_nodes[c.node];
      btVector3& x = packed_ ? x_[c.node] : n.m_x;
      const btVector3 va = table_->getVelocityInLocalPoint(c.c1) * dt;
      const btVector3 vr = (x - n.m_q) - va;
      const btScalar dn = btDot(vr, c.normal);
      if (dn <= SIMD_EPSILON) {
        const btScalar dp = btMin(btDot(x, c.normal) + c.offset, mrg);
        const btVector3 fv = vr - c.normal * dn;
        const btVector3 impulse = c.c0 * (vr - fv * c.c3 + c.normal * (dp * hardness));
        x -= impulse * c.c2;
      }
    }
  }

  struct TableContact {
    int node = 0;
    btVector3 normal{0, 0, 0};
    btScalar offset = 0;
    btMatrix3x3 c0;
    btVector3 c1{0, 0, 0};
    btScalar c2 = 0;
    btScalar c3 = 0;
  };

  btSoftBody* cloth_ = nullptr;
  bool batched_ = false;
  bool own_table_ = false;
  bool exact_table_ = false;
  const btRigidBody* table_ = nullptr;
  btVector3 table_half_{0, 0, 0};
  std::vector<TableContact> contacts_;  // preallocated: one per node at most
  size_t num_contacts_ = 0;
  std::vector<int32_t> lane_link_;
  LinkLanes lanes_;
  bool packed_ = false;
  std::vector<btVector3> x_;  // the positions during a packed solve
  bool constants_stale_ = true;
};

}  // namespace

struct BulletCloth::Impl {
  ClothSolver solver_override;  // outlives `world`, which points at it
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
    if (world && table && table->isInWorld()) world->removeRigidBody(table.get());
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
      o.batched_links || o.own_table_contacts ? &m->solver_override : nullptr);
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
  if (o.own_table_contacts) {
    m->solver_override.SetTable(m->table.get(), o.exact_table_contacts);
  } else {
    m->world->addRigidBody(m->table.get());
  }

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
  if (o.batched_links || o.own_table_contacts) m->solver_override.Attach(cloth, o.batched_links);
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
  impl_->solver_override.MassesChanged();
}

void BulletCloth::Step(double dt) {
  // maxSubSteps = 0: exactly one internal step of dt (no accumulator, no interpolation).
  impl_->world->stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
}

}  // namespace vrg
