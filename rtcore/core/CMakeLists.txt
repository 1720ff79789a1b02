find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

# The loop and its state machine, as a library so that the tests drive it tick by tick.
add_library(archi_core STATIC
  command_check.cpp
  core.cpp
  core_commands.cpp
  loop_runner.cpp
  loop_statistics.cpp
  planner.cpp
  realtime.cpp
)
target_include_directories(archi_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(archi_core PUBLIC archi_protocol archi_motion Threads::Threads PRIVATE archi_warnings)

add_executable(archi-rtcore main.cpp options.cpp)
target_link_libraries(archi-rtcore PRIVATE archi_core Boost::program_options archi_warnings)
install(TARGETS archi-rtcore RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rtcore)
