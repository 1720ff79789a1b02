# The Comedi drive backend, compiled once and linked twice (rtcore/core/CMakeLists.txt):
#   archi-rtcore              + libcomedi          --plant comedi (and sim)
#   archi-rtcore-comedi-sim   + archi_sim_board    --plant comedi-sim (archi-rtcore execs it)
# The backend's object code is the same in both; only the library that defines the comedilib
# functions differs. Two executables rather than one with a plug-in: no dlopen, no symbol
# interposition in the real-time process, and the real build cannot reach the simulated board.
find_package(PkgConfig REQUIRED)
pkg_check_modules(COMEDILIB REQUIRED IMPORTED_TARGET GLOBAL comedilib)

add_library(archi_comedi_backend OBJECT comedi_drives.cpp)
target_include_directories(archi_comedi_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Only the header of comedilib: which library defines its functions is the executable's choice.
target_include_directories(archi_comedi_backend SYSTEM PUBLIC ${COMEDILIB_INCLUDE_DIRS})
target_link_libraries(archi_comedi_backend PUBLIC archi_plant PRIVATE archi_warnings)

# The simulated board: comedilib's functions on the plant model.
add_library(archi_sim_board STATIC sim_board.cpp)
target_include_directories(archi_sim_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(archi_sim_board SYSTEM PUBLIC ${COMEDILIB_INCLUDE_DIRS})
target_link_libraries(archi_sim_board PUBLIC archi_motion PRIVATE archi_warnings)
