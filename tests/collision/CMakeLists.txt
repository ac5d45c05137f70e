# One test executable for the collision module.
if(NOT TARGET safemanip::collision)
  return()
endif()
# FCL and OctoMap are linked directly too: the tests compare against plain FCL and build octrees.
safemanip_add_test(test_collision
  SOURCES
    test_collision_world.cpp
    test_motion_validator.cpp
    test_voxel_obstacle_model.cpp
    test_voxel_distance.cpp
    test_point_classifier.cpp
    ../common/allocation_counter.cpp
  LIBS safemanip::collision fcl octomap)
