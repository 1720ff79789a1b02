# Reliability: the fault matrix, bad input, ownership, stopping and strategy changes against
# real archi-rtcore processes (label `reliability`: real processes, and in CI under each
# sanitizer too), and archi-soak, a bounded endurance run (packaging/reliability.sh soak
# SECONDS; in ctest only under a sanitizer).
archi_add_test(reliability_fault_test SOURCES fault_matrix_test.cpp LIBS archi_protocol archi_motion archi_model
               LABEL reliability PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
target_include_directories(reliability_fault_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
add_dependencies(reliability_fault_test archi-rtcore)
archi_add_test(reliability_bad_input_test SOURCES bad_input_test.cpp LIBS archi_protocol archi_motion archi_model
               LABEL reliability PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
target_include_directories(reliability_bad_input_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
add_dependencies(reliability_bad_input_test archi-rtcore)
archi_add_test(reliability_ownership_test SOURCES ownership_test.cpp LIBS archi_protocol archi_motion archi_model
               LABEL reliability PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
target_include_directories(reliability_ownership_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
add_dependencies(reliability_ownership_test archi-rtcore)

archi_add_test(reliability_stop_test SOURCES stop_test.cpp LIBS archi_protocol archi_motion archi_model
               LABEL reliability PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
target_include_directories(reliability_stop_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
add_dependencies(reliability_stop_test archi-rtcore archi-ctl)

archi_add_test(reliability_strategy_test SOURCES strategy_change_test.cpp fastest_move_test.cpp LIBS archi_protocol archi_motion archi_model
               LABEL reliability PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
target_include_directories(reliability_strategy_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
add_dependencies(reliability_strategy_test archi-rtcore archi-ctl)

find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
add_executable(archi-soak soak.cpp)
target_include_directories(archi-soak PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
target_link_libraries(archi-soak PRIVATE archi_program archi_protocol archi_motion Boost::program_options GTest::gtest
                      archi_warnings)
target_compile_definitions(archi-soak PRIVATE ARCHI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              ARCHI_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(archi-soak archi-rtcore)
archi_label_target(archi-soak reliability)

# In a sanitizer build, one canary per sanitizer commits the defect it exists to find; each
# test passes only when the sanitizer reports it under the options of the test preset.
if(ARCHI_SANITIZE)
  find_package(Threads REQUIRED)
  add_executable(sanitizer_canary sanitizer_canary.cpp)
  target_link_libraries(sanitizer_canary PRIVATE Threads::Threads archi_warnings)
  archi_label_target(sanitizer_canary threads)
  set(canaries)
  if(ARCHI_SANITIZE MATCHES "address")
    list(APPEND canaries "HeapOverflow|heap-overflow|AddressSanitizer: heap-buffer-overflow"
         "Leak|leak|LeakSanitizer: detected memory leaks")
  endif()
  if(ARCHI_SANITIZE MATCHES "undefined")
    list(APPEND canaries "SignedOverflow|signed-overflow|runtime error: signed integer overflow")
  endif()
  if(ARCHI_SANITIZE MATCHES "thread")
    list(APPEND canaries "DataRace|data-race|ThreadSanitizer: data race")
  endif()
  foreach(canary IN LISTS canaries)
    string(REPLACE "|" ";" fields "${canary}")
    list(GET fields 0 name)
    list(GET fields 1 defect)
    list(GET fields 2 report)
    # Through sh: the sanitizers abort (abort_on_error=1), which CTest would count as a failure
    # whatever the output says.
    add_test(NAME SanitizerCanary.${name}IsReported
             COMMAND sh -c "\"$0\" ${defect}; echo \"sanitizer_canary exit status $?\""
                     $<TARGET_FILE:sanitizer_canary>)
    set_tests_properties(SanitizerCanary.${name}IsReported PROPERTIES PASS_REGULAR_EXPRESSION "${report}"
                         LABELS threads)
  endforeach()
  # The soak's random programs, moves, strategy changes and e-stops, with the core and the
  # client instrumented (CI runs the full 120 s soak on the optimised build).
  add_test(NAME Soak.ThirtySecondsUnderTheSanitizer COMMAND archi-soak --seconds 30)
  set_tests_properties(Soak.ThirtySecondsUnderTheSanitizer PROPERTIES RUN_SERIAL TRUE TIMEOUT 180
                       LABELS reliability)
endif()
