archi_shared_library(program
  SOURCES program_error.cpp line_words.cpp parse_program.cpp load_program.cpp plan_program.cpp
          continuous_path.cpp corner_blend.cpp fastest_program.cpp feed_caps.cpp
          fastest_in_windows.cpp plan_within_limits.cpp
          run_from_line.cpp plan_in_windows.cpp planned_segments.cpp
  PUBLIC archi_motion archi_protocol)
