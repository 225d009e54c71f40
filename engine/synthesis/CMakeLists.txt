# circumplex_synthesis: Ceres cost functors (costs/), full-body IK, foot
# contacts and joint limits; the per-keyframe rule optimiser joins by the
# glob. Depends on motion here; the optimiser adds model and features.
find_package(Ceres REQUIRED)
file(GLOB circumplex_synthesis_sources CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/*.cc"
  "${CMAKE_CURRENT_SOURCE_DIR}/costs/*.cc")
add_library(circumplex_synthesis ${circumplex_synthesis_sources})
target_link_libraries(circumplex_synthesis PUBLIC circumplex_motion Ceres::ceres)
target_link_libraries(circumplex_synthesis PUBLIC circumplex_model circumplex_features)
