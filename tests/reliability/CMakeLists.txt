# Reliability: the fault matrix and bad input against real archi-rtcore processes (CI), and
# archi-soak, a bounded endurance run (packaging/reliability.sh soak SECONDS), not in ctest.
archi_add_test(reliability_fault_test SOURCES fault_matrix_test.cpp LIBS archi_protocol archi_motion archi_model
               PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
target_include_directories(reliability_fault_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
add_dependencies(reliability_fault_test archi-rtcore)
archi_add_test(reliability_bad_input_test SOURCES bad_input_test.cpp LIBS archi_protocol archi_motion archi_model
               PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
target_include_directories(reliability_bad_input_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
add_dependencies(reliability_bad_input_test archi-rtcore)

find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
add_executable(archi-soak soak.cpp)
target_include_directories(archi-soak PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore)
target_link_libraries(archi-soak PRIVATE archi_program archi_protocol archi_motion Boost::program_options GTest::gtest
                      archi_warnings)
target_compile_definitions(archi-soak PRIVATE ARCHI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              ARCHI_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(archi-soak archi-rtcore)
