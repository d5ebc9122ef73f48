# Tests mirror the source tree. Every test has one tier label:
#   unit         seconds each; the inner loop (ctest -L unit)
#   integration  end to end on small inputs (the CLI), and reconstructions
#                of whole real cases (tests/integration)
#   study        shipped studies run, reported and merged end to end
#   fuzz         the parsers' libFuzzer targets (the asan preset builds them)
#   gate         the regression gate against its committed baseline
# and, where the sanitizer build runs it beside the unit tier, the extra
# label parsers (the malformed-input corpus).
find_package(GTest REQUIRED)
include(GoogleTest)

get_filename_component(RVBENCH_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)

# The paths the tests use, compiled into one file (tests/support/test_paths.h).
add_library(rvbench_test_paths STATIC support/test_paths.cpp)
target_include_directories(rvbench_test_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(rvbench_test_paths PRIVATE
  RVBENCH_SHARED_DATA="${RVBENCH_SHARED_DATA}"
  RVBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  RVBENCH_BINARY="$<TARGET_FILE:rvbench>")
target_link_libraries(rvbench_test_paths PRIVATE rvbench_options)

function(rvbench_gtest name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main rvbench_test_paths rvbench_phantoms
    rvbench_recon rvbench_metrics nlohmann_json::nlohmann_json rvbench_options)
  foreach(lib rvbench_studies rvbench_reports)
    if(TARGET ${lib})
      target_link_libraries(${name} PRIVATE ${lib})
    endif()
  endforeach()
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 120)
endfunction()

if(RVBENCH_BUILD_TESTS)
  # The base library's tests link the base alone: a base that reached for
  # the method would not link.
  add_executable(test_base
    recon/base/test_atomic_file.cpp
    recon/base/test_image_geometry.cpp
    recon/base/test_iso_contour.cpp
    recon/base/test_polygon.cpp)
  target_link_libraries(test_base PRIVATE GTest::gtest_main rvbench_base rvbench_options)
  gtest_discover_tests(test_base PROPERTIES LABELS unit DISCOVERY_TIMEOUT 120)
  rvbench_gtest(test_phantoms unit
    phantoms/test_solid.cpp
    phantoms/test_acquisition.cpp
    phantoms/test_series.cpp
    phantoms/test_long_axis.cpp)
  rvbench_gtest(test_recon unit
    recon/test_allocator.cpp
    recon/test_reconstruct.cpp
    recon/contours/test_contour_io.cpp
    recon/contours/test_label_map.cpp
    recon/contours/test_nifti_io.cpp
    recon/contours/test_rtstruct_io.cpp
    recon/stack/test_stack.cpp
    recon/stack/test_breath_hold.cpp
    recon/stack/test_long_axis_sections.cpp
    recon/points/test_correspondence.cpp
    recon/points/test_cut_planes.cpp
    recon/points/test_long_axis_extension.cpp
    recon/points/test_medial_axis.cpp
    recon/points/test_point_set.cpp
    recon/points/test_sweep_interpolation.cpp
    recon/cut/test_cut_domain.cpp
    recon/cut/test_cut_surface.cpp
    recon/cut/test_delaunay.cpp
    recon/cut/test_dual_graph.cpp
    recon/cut/test_graph_cut.cpp
    recon/cut/test_label_repair.cpp
    recon/cut/test_terminals.cpp
    recon/cut/test_tet_topology.cpp
    recon/surface/test_low_angle_cleanup.cpp
    recon/surface/test_remeshing.cpp
    recon/surface/test_smoothing.cpp
    recon/surface/test_volume_restore.cpp
    recon/baselines/test_disc_summation.cpp
    recon/baselines/test_voxel_contours.cpp
    recon/baselines/test_shape_based.cpp)

  # The recon tests test the stages: they see its internal headers.
  target_include_directories(test_recon PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/recon ${CMAKE_SOURCE_DIR}/recon/src)

  # Study-sized reconstructions: tens of seconds each.
  rvbench_gtest(test_integration integration
    integration/test_study_sized.cpp)
  target_include_directories(test_integration PRIVATE ${CMAKE_SOURCE_DIR}/recon/src)

  rvbench_gtest(test_studies unit
    studies/test_bench_compare.cpp
    studies/test_parallel_for.cpp
    studies/test_process.cpp
    studies/test_summaries.cpp
    studies/test_gate.cpp
    studies/test_voxel_count.cpp)

  rvbench_gtest(test_metrics unit
    metrics/test_agreement.cpp
    metrics/test_mesh_metrics.cpp
    metrics/test_self_intersections.cpp)
  # test_self_intersections compares with CGAL's PMP::self_intersections.
  target_link_libraries(test_metrics PRIVATE CGAL::CGAL)

  add_test(NAME cli.phantom_determinism
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/phantom_determinism.sh $<TARGET_FILE:rvbench>)
  add_test(NAME cli.help_and_errors
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/help_and_errors.sh $<TARGET_FILE:rvbench> ${CMAKE_CURRENT_SOURCE_DIR}/data)
  add_test(NAME cli.study_runs
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/study_runs.sh $<TARGET_FILE:rvbench> ${CMAKE_SOURCE_DIR})
  add_test(NAME cli.malformed_inputs
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/malformed_inputs.sh $<TARGET_FILE:rvbench> ${CMAKE_CURRENT_SOURCE_DIR}/malformed ${RVBENCH_SANITIZE})
  add_test(NAME cli.nifti_crosscheck
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/nifti_crosscheck.sh $<TARGET_FILE:rvbench>)
  add_test(NAME cli.rtstruct_crosscheck
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/rtstruct_crosscheck.sh $<TARGET_FILE:rvbench>)
  add_test(NAME cli.label_map_cycle
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/label_map_cycle.sh $<TARGET_FILE:rvbench>)
  add_test(NAME cli.report_checks
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_checks.sh $<TARGET_FILE:rvbench> ${RVBENCH_SANITIZE})
  add_test(NAME cli.external_methods
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/external_methods.sh $<TARGET_FILE:rvbench> ${CMAKE_SOURCE_DIR})
  add_test(NAME cli.first_hour
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/first_hour.sh $<TARGET_FILE:rvbench>)
  add_test(NAME cli.long_axis
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/long_axis.sh $<TARGET_FILE:rvbench>)
  set_tests_properties(cli.phantom_determinism cli.long_axis cli.first_hour cli.nifti_crosscheck
    cli.rtstruct_crosscheck cli.label_map_cycle PROPERTIES LABELS integration)
  set_tests_properties(cli.help_and_errors cli.malformed_inputs PROPERTIES LABELS "integration;parsers")
  set_tests_properties(cli.study_runs cli.report_checks cli.external_methods PROPERTIES LABELS study)
  # No function over 100 lines outside tests/ (Universal Ctags reads them).
  add_test(NAME lint.function_size
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint/function_size.sh ${CMAKE_SOURCE_DIR} 100)
  set_tests_properties(lint.function_size PROPERTIES LABELS unit)
  # Copies of a run degraded just past one rule each (tests/gate/run_gate.sh).
  add_executable(gate_degrade gate/degrade_run.cpp)
  target_link_libraries(gate_degrade PRIVATE rvbench_studies rvbench_metrics rvbench_options)
  add_test(NAME gate.baseline
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gate/run_gate.sh $<TARGET_FILE:rvbench>
      ${CMAKE_SOURCE_DIR} $<TARGET_FILE:gate_degrade>)
  # The longest test: started first, so that it runs beside the others.
  set_tests_properties(gate.baseline PROPERTIES LABELS gate COST 10000)
endif()

if(RVBENCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  foreach(bench bench_recon bench_metrics)
    add_executable(${bench} bench/${bench}.cpp)
    target_link_libraries(${bench} PRIVATE benchmark::benchmark rvbench_phantoms rvbench_recon rvbench_metrics rvbench_options)
  endforeach()
  # BM_CohortCycle reads studies/paper-cohort.json.
  target_link_libraries(bench_recon PRIVATE rvbench_studies)
  target_link_libraries(bench_recon PRIVATE rvbench_test_paths)
  target_include_directories(bench_recon PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/recon ${CMAKE_SOURCE_DIR}/recon/src)
endif()

# libFuzzer targets of the input parsers (clang; the asan preset builds them),
# each run for a bounded time by ctest (label fuzz) from the seed corpus:
# valid examples plus the malformed-input corpus.
if(RVBENCH_FUZZ)
  set(RVBENCH_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz target runs under ctest")
  foreach(target contours_json bivme study nifti rtstruct mesh)
    add_executable(fuzz_${target} fuzz/fuzz_${target}.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE RVBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    target_link_libraries(fuzz_${target} PRIVATE rvbench_recon rvbench_metrics rvbench_options nlohmann_json::nlohmann_json)
    if(target STREQUAL "study")
      target_link_libraries(fuzz_${target} PRIVATE rvbench_studies)
    endif()
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    add_test(NAME fuzz.${target}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh $<TARGET_FILE:fuzz_${target}> ${target}
              ${CMAKE_SOURCE_DIR} ${RVBENCH_FUZZ_SECONDS})
    set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 900)
  endforeach()
endif()
