# libFuzzer targets, one per parser that takes outside input. Each has a seed corpus in
# corpus/<name>/; `packaging/reliability.sh fuzz SECONDS` runs them all. They are built in the
# asan tree (preset asan), beside the sanitizer tests, so the libraries are compiled once.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT ARCHI_SANITIZE MATCHES "address")
  message(FATAL_ERROR "ARCHI_BUILD_FUZZERS needs clang and ARCHI_SANITIZE=address,undefined: "
                      "configure with the 'asan' preset")
endif()

# libFuzzer steers by the coverage of the code it feeds: the parsers' libraries are instrumented
# for it. The rest of the tree is not, so that the cores the asan tests start keep their 2 kHz
# (archi_command_check runs in the core's tick, a few records a tick at most).
foreach(parser archi_config archi_command_check archi_program)
  target_compile_options(${parser} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

function(archi_add_fuzzer name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

archi_add_fuzzer(fuzz_config fuzz_config.cpp archi_config)
archi_add_fuzzer(fuzz_command fuzz_command.cpp archi_command_check)
archi_add_fuzzer(fuzz_gcode fuzz_gcode.cpp archi_program)
