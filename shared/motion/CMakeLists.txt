archi_shared_library(motion
  SOURCES plan_check.cpp simulation.cpp fastest_motion.cpp
  PUBLIC archi_control archi_plant)
