# rvbench_studies: study files, the case runner (resume, shards), summaries.
add_library(rvbench_studies
  src/study.cpp
  src/runner.cpp
  src/gate.cpp
  src/bench_compare.cpp
  src/parallel_for.cpp
  src/process.cpp
  src/external_method.cpp
)
target_include_directories(rvbench_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rvbench_studies
  PUBLIC rvbench_phantoms rvbench_recon rvbench_metrics nlohmann_json::nlohmann_json
  PRIVATE rvbench_options)
