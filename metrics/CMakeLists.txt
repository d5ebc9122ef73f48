# rvbench_metrics: mesh I/O and every measurement: volume, surface distance,
# quality, validity, agreement. Built on rvbench_base, never on the method.
add_library(rvbench_metrics
  src/mesh_io.cpp
  src/volume.cpp
  src/validity.cpp
  src/agreement.cpp
  src/distance.cpp
  src/quality.cpp
)
target_include_directories(rvbench_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rvbench_metrics
  PUBLIC rvbench_base Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE CGAL::CGAL ${VTK_LIBRARIES} Boost::boost rvbench_options)
target_include_directories(rvbench_metrics PRIVATE ${NANOFLANN_INCLUDE_DIR})
