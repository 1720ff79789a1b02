find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

archi_shared_library(config
  SOURCES machine_config.cpp find_machine_config.cpp
  PUBLIC archi_distribution
  PRIVATE PkgConfig::TOMLPP)
# Where find_machine_config() looks while a program runs from its build tree.
set_source_files_properties(src/find_machine_config.cpp PROPERTIES COMPILE_DEFINITIONS
  "ARCHI_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";ARCHI_BINARY_DIR=\"${PROJECT_BINARY_DIR}\"")
