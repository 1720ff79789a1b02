find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

add_library(archi_model STATIC
  kinematics.cpp
  jacobian.cpp
  three_drive_statics.cpp
  workspace.cpp
  force_distribution.cpp
  machine_config.cpp
  find_machine_config.cpp
  pose_text.cpp
)
add_library(archi::model ALIAS archi_model)
target_include_directories(archi_model PUBLIC ${PROJECT_SOURCE_DIR}/shared/include)
target_link_libraries(archi_model PUBLIC Eigen3::Eigen PRIVATE PkgConfig::TOMLPP archi_warnings)
set_target_properties(archi_model PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Where find_machine_config() looks while a program runs from its build tree.
set_source_files_properties(find_machine_config.cpp PROPERTIES COMPILE_DEFINITIONS
  "ARCHI_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";ARCHI_BINARY_DIR=\"${PROJECT_BINARY_DIR}\"")
