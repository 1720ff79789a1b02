# The project's shared code, used by the core, the console and the tools. No Qt; no I/O in
# the maths. One folder an area, one static library an area, and each library exports only
# its own headers (<area>/include/archi/<area>/), so that code can include a header only
# from a library it links. Each library uses only those above it (and, through them, theirs):
#
#   archi_model         ← Eigen         geometry, kinematics, Jacobian, statics, dynamics,
#                                       workspace, poses as text
#   archi_distribution  ← model         the force distribution strategies
#   archi_config        ← distribution  every settings struct, the configuration file (toml++)
#   archi_trajectory    ← config        paths, profiles, jog, feed constraints, time-optimal feed
#   archi_plant         ← config        the drive interface (DriveIo), the simulated plant
#   archi_control       ← trajectory    the Cartesian PD with feed-forward and distribution
#   archi_protocol      ← trajectory    shared-memory layout, rings, commands, client library
#   archi_motion        ← control, plant   plan checks, simulation, the fastest move
#   archi_program       ← motion, protocol the G-code of machining programs: parse, plan, stream
#
# archi_shared_library(AREA SOURCES... [PUBLIC deps...] [PRIVATE deps...]) defines
# archi_AREA (alias archi::AREA) from AREA/src/, exporting AREA/include.
function(archi_shared_library area)
  cmake_parse_arguments(PARSE_ARGV 1 LIB "" "" "SOURCES;PUBLIC;PRIVATE")
  list(TRANSFORM LIB_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/src/)
  add_library(archi_${area} STATIC ${LIB_SOURCES})
  add_library(archi::${area} ALIAS archi_${area})
  target_include_directories(archi_${area} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(archi_${area} PUBLIC ${LIB_PUBLIC} PRIVATE archi_warnings ${LIB_PRIVATE})
  set_target_properties(archi_${area} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

foreach(area model distribution config trajectory control plant motion protocol program)
  add_subdirectory(${area})
endforeach()
