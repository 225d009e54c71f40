# The engine: no gRPC, no Protobuf services. Libraries depend one way:
# common <- motion <- features <- model <- synthesis.

add_library(circumplex_common
  common/allocator_tuning.cc
  common/interval.cc
  common/status.cc
  common/stop_token.cc
)
target_include_directories(circumplex_common PUBLIC ${PROJECT_SOURCE_DIR})

add_library(circumplex_motion
  motion/bvh_reader.cc
  motion/body_part.cc
  motion/bvh_writer.cc
  motion/clip.cc
  motion/forward_kinematics.cc
  motion/humanoid.cc
  motion/resample.cc
  motion/rotation.cc
  motion/skeleton.cc
)
target_link_libraries(circumplex_motion PUBLIC circumplex_common Eigen3::Eigen)

# Each later module owns its CMakeLists.txt.
foreach(module features model synthesis)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()
