add_library(archi_motion STATIC
  dynamics.cpp
  compliant_dynamics.cpp
  profile.cpp
  sample.cpp
  path.cpp
  jog.cpp
  plant.cpp
  simulated_drives.cpp
  cartesian_controller.cpp
  plan_check.cpp
  simulation.cpp
  feed_constraints.cpp
  fastest_motion.cpp
  time_optimal_feed.cpp
)
add_library(archi::motion ALIAS archi_motion)
target_link_libraries(archi_motion PUBLIC archi_model PRIVATE archi_warnings)
set_target_properties(archi_motion PROPERTIES POSITION_INDEPENDENT_CODE ON)
