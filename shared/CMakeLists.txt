# The project's shared code, used by the core, the console and the tools. No Qt; no I/O in
# the maths. The header folders of include/archi/ depend one way (no folder includes one that
# includes it back); config/ holds every settings struct, so that what is configured includes
# config/ and never the other way:
#   model ← distribution ← config ← trajectory ← control ← motion ← program
#                          config ← plant ← motion
#   trajectory ← protocol ← program (protocol: the wire forms of segments and strategies)
# The libraries, each with its own folder under src/:
#   archi_model     geometry, kinematics, Jacobian, workspace, force distribution, configuration
#   archi_motion    trajectories, plant model, Cartesian controller, plan checks
#   archi_protocol  shared-memory layout, command/telemetry rings, client library
#   archi_program   the G-code subset of machining programs
foreach(area model motion protocol program)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${area}/CMakeLists.txt)
    add_subdirectory(src/${area})
  endif()
endforeach()
