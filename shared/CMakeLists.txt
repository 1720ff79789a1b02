# archi_shared: the maths and protocol both programs use. No Qt, no I/O in the maths.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

add_library(archi_shared STATIC
  src/kinematics.cpp
  src/jacobian.cpp
  src/workspace.cpp
  src/force_distribution.cpp
  src/machine_config.cpp
)
add_library(archi::shared ALIAS archi_shared)
target_include_directories(archi_shared PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(archi_shared PUBLIC Eigen3::Eigen PRIVATE PkgConfig::TOMLPP archi_warnings)
set_target_properties(archi_shared PROPERTIES POSITION_INDEPENDENT_CODE ON)
