# Tests of archi_model, archi_distribution and archi_config: kinematics, Jacobian, force
# distribution, workspace, configuration.
# random_cases.hpp and glpk_chebyshev.hpp are shared with tests/bench (included by path).
include(${CMAKE_CURRENT_SOURCE_DIR}/glpk.cmake)

archi_add_test(archi_model_tests
  SOURCES test_kinematics.cpp test_jacobian.cpp test_distribution.cpp test_min_infinity_norm.cpp
          test_workspace.cpp test_config.cpp test_pose_text.cpp test_null_space_distribution.cpp
          test_three_drive_statics.cpp
  LIBS archi_config archi_trajectory GLPK::glpk)

# The random test cases, for other test folders and the benchmark.
add_library(archi_model_testing INTERFACE)
target_include_directories(archi_model_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(archi_model_testing INTERFACE archi_model)
