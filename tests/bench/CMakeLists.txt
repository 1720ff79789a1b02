# archi-bench: Google Benchmark timings of the real-time functions. Not a test: timings go
# to the console, never into an assert (shared, noisy machines). The one CTest entry only
# proves that it runs.
find_package(benchmark REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/../model/glpk.cmake)

add_executable(archi-bench model_bench.cpp)
target_link_libraries(archi-bench PRIVATE archi_model GLPK::glpk benchmark::benchmark
                                          benchmark::benchmark_main archi_warnings)
# The motion library's benchmarks join the same executable once they exist (no main of their own).
if(TARGET archi_motion AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/motion_bench.cpp)
  target_sources(archi-bench PRIVATE motion_bench.cpp)
  target_link_libraries(archi-bench PRIVATE archi_motion)
endif()

add_test(NAME archi-bench.smoke
         COMMAND archi-bench --benchmark_min_time=0.01 --benchmark_filter=MinInfinity)
set_tests_properties(archi-bench.smoke PROPERTIES LABELS unit)
archi_label_target(archi-bench unit)
