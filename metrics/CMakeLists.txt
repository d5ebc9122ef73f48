# rvbench_metrics: the base layer (mesh type, mesh I/O, atomic files, errors)
# and every measurement: volume, surface distance, quality, validity, agreement.
add_library(rvbench_metrics
  src/core/atomic_file.cpp
  src/core/vtk_error_capture.cpp
  src/mesh_io.cpp
  src/volume.cpp
  src/validity.cpp
  src/agreement.cpp
  src/distance.cpp
  src/quality.cpp
)
target_include_directories(rvbench_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rvbench_metrics
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE CGAL::CGAL ${VTK_LIBRARIES} Boost::boost rvbench_options)
target_include_directories(rvbench_metrics PRIVATE ${NANOFLANN_INCLUDE_DIR})
