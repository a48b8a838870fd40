# vrg_cloth: the cloth simulator: the compiled model and mutable state (cloth_sim.h), the Bullet
# backend, batched link solving, self-collision, kinematic hands and fingertip grasping, coverage,
# and the physics scenarios. Bullet stays private to bullet_cloth.cc.
vrg_add_library(vrg_cloth
  SOURCES box_scan.cc bullet_cloth.cc cloth_sim.cc continuous_collision.cc coverage.cc hand_model.cc
          link_batches.cc normal_cone_bvh.cc scenarios.cc self_collision.cc
  PUBLIC vrg_garment
  PRIVATE ${BULLET_LIBRARIES})
set_source_files_properties(bullet_cloth.cc PROPERTIES COMPILE_OPTIONS "-isystem;${BULLET_INCLUDE_DIRS}")

if(VRG_BUILD_TESTS)
  vrg_add_test(cloth_test SOURCES bullet_cloth_test.cc cloth_sim_test.cc continuous_collision_test.cc
                                 link_batches_test.cc normal_cone_bvh_test.cc
               LIBS vrg_cloth)
endif()
