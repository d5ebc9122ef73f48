# rvbench_base: the vocabulary every library shares and none of the method:
# errors, JSON field helpers, atomic files, the triangle mesh, the contour
# data model (slices, DICOM geometry, label volumes), 2D polygons and
# iso-contours. Dependencies: Eigen and nlohmann-json in its headers; VTK's
# core, data model and 2D flying edges (iso-contours, VTK error capture) and
# nanoflann inside its sources. No CGAL, TetGen, max-flow or DICOM library.
add_library(rvbench_base
  src/atomic_file.cpp
  src/format_kind.cpp
  src/vtk_error_capture.cpp
  src/triangle_mesh.cpp
  src/contours.cpp
  src/image_geometry.cpp
  src/label_volume.cpp
  src/polygon.cpp
  src/iso_contour.cpp
)
target_include_directories(rvbench_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(rvbench_base PRIVATE ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(rvbench_base
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore rvbench_options)
