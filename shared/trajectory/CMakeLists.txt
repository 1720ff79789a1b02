archi_shared_library(trajectory
  SOURCES profile.cpp path.cpp sample.cpp jog.cpp feed_constraints.cpp time_optimal_feed.cpp
  PUBLIC archi_config)
