# circumplex_model: the learning maths (pose clusters, normalisation,
# feature selection, PCA, RBF regression, the emotion space) and, joining
# by the glob, the model bundle and trainer. Depends on features only.
file(GLOB circumplex_model_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
add_library(circumplex_model ${circumplex_model_sources})
target_link_libraries(circumplex_model PUBLIC circumplex_features)
target_link_libraries(circumplex_model PUBLIC circumplex_proto protobuf::libprotobuf Threads::Threads)
