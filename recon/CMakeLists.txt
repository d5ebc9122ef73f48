# rvbench_recon: the contour readers and writers, the paper's method and the
# baselines. Public headers in include/recon/; the stages' headers are internal.
add_library(rvbench_recon
  src/contours/contour_json.cpp
  src/contours/bivme_reader.cpp
  src/contours/bivme_writer.cpp
  src/contours/read_contours.cpp
  src/contours/label_map.cpp
  src/contours/nifti_io.cpp
  src/contours/rtstruct_io.cpp
  src/baselines/disc_summation.cpp
  src/baselines/voxel_contours.cpp
  src/baselines/shape_based.cpp
  src/stack/stack.cpp
  src/stack/breath_hold.cpp
  src/stack/long_axis_sections.cpp
  src/points/medial_axis.cpp
  src/points/correspondence.cpp
  src/points/point_set.cpp
  src/points/point_set_matching.cpp
  src/points/point_set_interpolation.cpp
  src/points/point_set_ends.cpp
  src/points/long_axis_extension.cpp
  src/points/sweep_interpolation.cpp
  src/points/cut_planes.cpp
  src/points/cut_plane_interpolation.cpp
  src/cut/delaunay_tetgen.cpp
  src/cut/delaunay_cgal.cpp
  src/cut/cut_domain.cpp
  src/cut/terminals.cpp
  src/cut/dual_graph.cpp
  src/cut/label_repair.cpp
  src/cut/cut_surface.cpp
  src/cut/boundary.cpp
  src/cut/graph_cut.cpp
  src/cut/tet_topology.cpp
  src/surface/smoothing.cpp
  src/surface/remeshing.cpp
  src/surface/volume_restore.cpp
  src/surface/safe_remeshing.cpp
  src/surface/low_angle_cleanup.cpp
  src/surface/low_angle_edits.cpp
  src/surface/low_angle_tips.cpp
  src/reconstruct.cpp
  src/params.cpp
  src/allocator.cpp
)
target_include_directories(rvbench_recon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rvbench_recon
  PUBLIC rvbench_base rvbench_metrics Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE nlohmann_json::nlohmann_json CGAL::CGAL ZLIB::ZLIB DCMTK::dcmdata ${VTK_LIBRARIES} PkgConfig::MAXFLOW ${TETGEN_LIBRARY} rvbench_options)
# The stage headers (src/<stage>/*.h) are internal: recon's sources and its
# own tests and benchmarks see them, the other libraries only include/.
target_include_directories(rvbench_recon PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${TETGEN_INCLUDE_DIR}
  ${NANOFLANN_INCLUDE_DIR})
