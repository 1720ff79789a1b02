archi_add_test(archi_program_tests
  SOURCES parse_program_test.cpp parse_errors_test.cpp plan_program_test.cpp
          example_programs_test.cpp load_program_test.cpp continuous_path_test.cpp
          run_from_line_test.cpp work_offsets_test.cpp fastest_program_test.cpp
          corner_blend_test.cpp plan_in_windows_test.cpp fastest_in_windows_test.cpp
  LIBS archi_program archi_model archi_motion)

# The planning thread of archi-ctl run and the console, alone.
archi_add_test(archi_planned_segments_test
  SOURCES planned_segments_test.cpp
  LIBS archi_program archi_protocol LABEL threads)
