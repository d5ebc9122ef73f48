# rvbench_reports: study results as HTML + Markdown with VTK figures.
add_library(rvbench_reports
  src/plots.cpp
  src/report.cpp
  src/sections.cpp
  src/method_comparison.cpp
  src/volume_bias.cpp
  src/validation.cpp
)
target_include_directories(rvbench_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rvbench_reports
  PUBLIC rvbench_studies rvbench_metrics
  PRIVATE CGAL::CGAL Boost::boost ${VTK_LIBRARIES} rvbench_options)
vtk_module_autoinit(TARGETS rvbench_reports MODULES ${VTK_LIBRARIES})
