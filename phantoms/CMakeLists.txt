# rvbench_phantoms: analytic shapes with exact truth, motion, acquisition, noise.
add_library(rvbench_phantoms
  src/solid.cpp
  src/solid_section.cpp
  src/solid_volume.cpp
  src/solid_distance.cpp
  src/solid_json.cpp
  src/shapes.cpp
  src/shape_params.cpp
  src/reference_mesh.cpp
  src/mesh_shape.cpp
  src/motion.cpp
  src/noise.cpp
  src/cohort.cpp
  src/acquisition.cpp
  src/long_axis.cpp
  src/phantom.cpp
)
target_include_directories(rvbench_phantoms PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(rvbench_phantoms PRIVATE ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(rvbench_phantoms
  PUBLIC rvbench_base rvbench_metrics Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE Boost::boost ${VTK_LIBRARIES} rvbench_options)
