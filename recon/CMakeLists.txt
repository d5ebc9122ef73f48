# rvbench_recon: the contour data model and readers, and the paper's method.
add_library(rvbench_recon
  src/contours.cpp
  src/image_geometry.cpp
  src/contour_json.cpp
  src/disc_summation.cpp
)
target_include_directories(rvbench_recon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rvbench_recon
  PUBLIC rvbench_metrics Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json rvbench_options)
