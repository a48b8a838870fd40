#include "sim/garment/mesh_topology.h"

#include <gtest/gtest.h>

namespace vrg {
namespace {

using Faces = std::vector<std::array<int32_t, 3>>;

TEST(MeshTopologyTest, ClosedTetrahedron) {
  const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const Faces f = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  const MeshReport r = AnalyzeMesh(p, f);
  EXPECT_EQ(r.edges, 6);
  EXPECT_EQ(r.boundary_loops, 0);
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_EQ(r.components, 1);
  EXPECT_TRUE(r.Manifold());
  EXPECT_TRUE(r.ConsistentlyOriented());
}

TEST(MeshTopologyTest, SquareWithAnglesAndOneLoop) {
  const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const MeshReport r = AnalyzeMesh(p, {{0, 1, 2}, {0, 2, 3}});
  EXPECT_EQ(r.boundary_edges, 4);
  EXPECT_EQ(r.boundary_loops, 1);
  EXPECT_EQ(r.euler_characteristic, 1);
  EXPECT_NEAR(r.min_angle_deg, 45, 1e-9);
  EXPECT_NEAR(r.max_angle_deg, 90, 1e-9);
  EXPECT_NEAR(r.min_area, 0.5, 1e-12);
}

TEST(MeshTopologyTest, FlippedFaceIsInconsistent) {
  const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const MeshReport r = AnalyzeMesh(p, {{0, 1, 2}, {0, 3, 2}});
  EXPECT_EQ(r.inconsistent_edges, 1);
  EXPECT_EQ(r.first_inconsistent_edge, (std::array<int32_t, 2>{0, 2}));
}

TEST(MeshTopologyTest, ThreeFacesOnOneEdgeAreNonManifold) {
  const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  const MeshReport r = AnalyzeMesh(p, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  EXPECT_EQ(r.nonmanifold_edges, 1);
  EXPECT_EQ(r.first_nonmanifold_edge, (std::array<int32_t, 2>{0, 1}));
  EXPECT_FALSE(r.Manifold());
}

TEST(MeshTopologyTest, BowTieVertexIsNonManifold) {
  const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  const MeshReport r = AnalyzeMesh(p, {{0, 1, 2}, {0, 3, 4}});
  EXPECT_EQ(r.nonmanifold_vertices, 1);
  EXPECT_EQ(r.first_nonmanifold_vertex, 0);
  EXPECT_EQ(r.components, 2);
}

TEST(MeshTopologyTest, CountsBadIndicesAndOrphans) {
  const std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}};
  const MeshReport r = AnalyzeMesh(p, {{0, 1, 2}, {0, 1, 9}, {1, 1, 2}});
  EXPECT_EQ(r.out_of_range_faces, 1);
  EXPECT_EQ(r.first_out_of_range_face, 1);
  EXPECT_EQ(r.repeated_index_faces, 1);
  EXPECT_EQ(r.unreferenced_vertices, 1);
  EXPECT_EQ(r.first_unreferenced_vertex, 3);
}

TEST(MeshTopologyTest, TriangleAngles) {
  const auto a = TriangleAnglesDeg({0, 0, 0}, {2, 0, 0}, {1, std::sqrt(3.0), 0});
  for (double x : a) EXPECT_NEAR(x, 60, 1e-9);
  const auto sliver = TriangleAnglesDeg({0, 0, 0}, {1, 0, 0}, {0.5, 1e-4, 0});
  EXPECT_LT(std::min({sliver[0], sliver[1], sliver[2]}), 0.02);
}

}  // namespace
}  // namespace vrg
