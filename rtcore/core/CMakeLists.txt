find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

# The first gate on every command record, alone so that its fuzzer builds nothing else.
add_library(archi_command_check STATIC command_check.cpp)
target_include_directories(archi_command_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(archi_command_check PUBLIC archi_protocol archi_model
                      PRIVATE archi_warnings)

# The loop and its state machine, as a library so that the tests drive it tick by tick.
add_library(archi_core STATIC
  client_watch.cpp
  command_gate.cpp
  command_replies.cpp
  core.cpp
  core_clock.cpp
  core_commands.cpp
  core_degraded.cpp
  core_plans.cpp
  degraded_stop.cpp
  degraded_stop_state.cpp
  homing_sequence.cpp
  jog_motion.cpp
  loop_runner.cpp
  loop_statistics.cpp
  operator_feed.cpp
  plan_exchange.cpp
  planner.cpp
  program_queue.cpp
  realtime.cpp
  spindle_output.cpp
  state_machine.cpp
  supervisor.cpp
  trajectory_follower.cpp
  work_offset_keeper.cpp
  work_offset_store.cpp
)
target_include_directories(archi_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(archi_core PUBLIC archi_command_check archi_protocol archi_motion Threads::Threads
                      PRIVATE PkgConfig::TOMLPP archi_warnings)

# Where archi-rtcore finds archi-rtcore-comedi-sim when installed (else: beside itself).
set(ARCHI_LIBEXEC_DIR ${CMAKE_INSTALL_FULL_LIBEXECDIR}/archi)

# The command line, compiled once for both executables below.
add_library(archi_rtcore_options OBJECT options.cpp)
target_link_libraries(archi_rtcore_options PUBLIC archi_core PRIVATE Boost::program_options
                      archi_warnings)

add_executable(archi-rtcore main.cpp)
target_compile_definitions(archi-rtcore PRIVATE ARCHI_LIBEXEC_DIR="${ARCHI_LIBEXEC_DIR}")
target_link_libraries(archi-rtcore PRIVATE archi_core archi_rtcore_options archi_comedi_backend PkgConfig::COMEDILIB
                      Boost::program_options archi_warnings)
install(TARGETS archi-rtcore RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rtcore)

# Linking the OBJECT library archi_comedi_backend adds its objects (compiled once) to each.
# The same core and the same backend objects, with the simulated board in place of libcomedi.
add_executable(archi-rtcore-comedi-sim main.cpp)
target_compile_definitions(archi-rtcore-comedi-sim PRIVATE ARCHI_COMEDI_SIM=1 ARCHI_LIBEXEC_DIR="${ARCHI_LIBEXEC_DIR}")
target_link_libraries(archi-rtcore-comedi-sim PRIVATE archi_core archi_rtcore_options archi_comedi_backend archi_sim_board
                      Boost::program_options archi_warnings)
install(TARGETS archi-rtcore-comedi-sim RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/archi COMPONENT rtcore)
