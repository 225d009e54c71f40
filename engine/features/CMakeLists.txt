# circumplex_features: Laban features over the motion core.
file(GLOB circumplex_features_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
add_library(circumplex_features ${circumplex_features_sources})
target_link_libraries(circumplex_features PUBLIC circumplex_motion)
