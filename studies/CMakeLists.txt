# rvbench_studies: study files, the case runner (resume, shards), summaries.
add_library(rvbench_studies
  src/study.cpp
  src/case_result.cpp
  src/series_cache.cpp
  src/run_unit.cpp
  src/run_folder.cpp
  src/results_io.cpp
  src/summaries.cpp
  src/methods/registry.cpp
  src/methods/graph_cut.cpp
  src/methods/disc_summation.cpp
  src/methods/voxel_contours.cpp
  src/methods/shape_based.cpp
  src/methods/external.cpp
  src/methods/voxel_count.cpp
  src/gate.cpp
  src/gate_compare.cpp
  src/phantom_export.cpp
  src/bench_compare.cpp
  src/parallel_for.cpp
  src/process.cpp
  src/external_method.cpp
)
target_include_directories(rvbench_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rvbench_studies
  PUBLIC rvbench_phantoms rvbench_recon rvbench_metrics nlohmann_json::nlohmann_json
  PRIVATE rvbench_options)
