# archi_program: the G-code subset of machining programs (parse, plan into segments).
add_library(archi_program STATIC
  program_error.cpp
  line_words.cpp
  parse_program.cpp
  load_program.cpp
  plan_program.cpp
  continuous_path.cpp
  corner_blend.cpp
  fastest_program.cpp
  plan_within_limits.cpp
  run_from_line.cpp
)
add_library(archi::program ALIAS archi_program)
target_link_libraries(archi_program PUBLIC archi_model archi_motion archi_protocol PRIVATE archi_warnings)
set_target_properties(archi_program PROPERTIES POSITION_INDEPENDENT_CODE ON)
