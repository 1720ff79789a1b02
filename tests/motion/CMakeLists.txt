# Tests of archi_motion: dynamics, plant, trajectories, plan checks, controller, and the
# paper's experiment end to end.
archi_add_test(archi_motion_tests
  SOURCES test_dynamics.cpp test_plant.cpp test_trajectory.cpp test_plan_check.cpp test_controller.cpp
          test_paper_move.cpp test_lambda_rate.cpp test_imperfect_robot.cpp
          test_compliant_plant.cpp
  LIBS archi_motion archi_model_testing)

# archi-sim run as a process.
if(TARGET archi-sim)
  archi_add_test(archi_sim_tests SOURCES test_archi_sim.cpp)
  target_compile_definitions(archi_sim_tests PRIVATE ARCHI_SIM="$<TARGET_FILE:archi-sim>")
  find_package(nlohmann_json 3.10 REQUIRED)
  target_link_libraries(archi_sim_tests PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(archi_sim_tests archi-sim)
endif()

# The time-optimal feed planner against brute force, a closed form and the plant.
archi_add_test(archi_feed_tests SOURCES test_time_optimal_feed.cpp LIBS archi_motion)
