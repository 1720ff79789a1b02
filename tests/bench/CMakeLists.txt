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
  target_sources(archi-bench PRIVATE motion_bench.cpp feed_bench.cpp)
  target_link_libraries(archi-bench PRIVATE archi_motion)
endif()

# The program planner's benchmarks (the contours of the continuous-path tests).
if(TARGET archi_program)
  target_sources(archi-bench PRIVATE program_bench.cpp)
  target_link_libraries(archi-bench PRIVATE archi_program)
  target_include_directories(archi-bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/program)

  # archi-plan-memory: archi-ctl run's client-side planning of a program file, its peak memory
  # and time (windowed, or --whole as before). Development tooling, not shipped.
  add_executable(archi-plan-memory plan_memory.cpp)
  target_link_libraries(archi-plan-memory PRIVATE archi_program archi_warnings)
  add_test(NAME archi-plan-memory.smoke
           COMMAND archi-plan-memory ${PROJECT_SOURCE_DIR}/resources/programs/cam-contour.ngc)
  set_tests_properties(archi-plan-memory.smoke PROPERTIES LABELS unit)
  archi_label_target(archi-plan-memory unit)
endif()

add_test(NAME archi-bench.smoke
         COMMAND archi-bench --benchmark_min_time=0.01 --benchmark_filter=MinInfinity)
set_tests_properties(archi-bench.smoke PROPERTIES LABELS unit)
archi_label_target(archi-bench unit)

# archi-console-bench: the console's display cost (replot rate; the whole window following
# moves, measured from outside by console_cpu.sh). Development tooling, not shipped.
if(ARCHI_BUILD_CONSOLE AND TARGET archi_console_ui)
  add_executable(archi-console-bench console_bench.cpp)
  target_link_libraries(archi-console-bench PRIVATE archi_console_ui archi_warnings)
  set_target_properties(archi-console-bench PROPERTIES BUILD_RPATH "${Qwt_LIBRARY_DIR}")
  add_test(NAME archi-console-bench.smoke COMMAND archi-console-bench --replot)
  set_tests_properties(archi-console-bench.smoke PROPERTIES ENVIRONMENT QT_QPA_PLATFORM=offscreen
                       LABELS unit)
  archi_label_target(archi-console-bench unit)
endif()
