# rvbench_recon: the contour data model and readers, and the paper's method.
add_library(rvbench_recon
  src/contours.cpp
  src/image_geometry.cpp
  src/contour_json.cpp
  src/bivme_reader.cpp
  src/disc_summation.cpp
  src/polygon.cpp
  src/stack.cpp
  src/iso_contour.cpp
  src/medial_axis.cpp
  src/correspondence.cpp
  src/point_set.cpp
  src/sweep_interpolation.cpp
  src/cut_planes.cpp
  src/delaunay_tetgen.cpp
  src/delaunay_cgal.cpp
  src/graph_cut.cpp
  src/tet_topology.cpp
  src/hc_laplacian.cpp
  src/remeshing.cpp
  src/safe_remeshing.cpp
  src/low_angle_cleanup.cpp
  src/reconstruct.cpp
  src/allocator.cpp
)
target_include_directories(rvbench_recon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rvbench_recon
  PUBLIC rvbench_metrics Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE nlohmann_json::nlohmann_json CGAL::CGAL ${VTK_LIBRARIES} PkgConfig::MAXFLOW ${TETGEN_LIBRARY} rvbench_options)
target_include_directories(rvbench_recon PRIVATE ${TETGEN_INCLUDE_DIR} ${NANOFLANN_INCLUDE_DIR})
