# libFuzzer targets, one per parser that takes outside input. Each has a seed corpus in
# corpus/<name>/; `packaging/reliability.sh fuzz SECONDS` runs them all.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ARCHI_BUILD_FUZZERS needs clang: configure with the 'fuzz' preset")
endif()

function(archi_add_fuzzer name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

archi_add_fuzzer(fuzz_config fuzz_config.cpp archi_config)
archi_add_fuzzer(fuzz_command fuzz_command.cpp archi_command_check)
archi_add_fuzzer(fuzz_gcode fuzz_gcode.cpp archi_program)
