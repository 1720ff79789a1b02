cmake_minimum_required(VERSION 3.25)
project(archi VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "ARCHI over-actuated parallel robot: real-time core and operator console")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(ARCHI_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(ARCHI_BUILD_CONSOLE "Build the Qt6/Qwt operator console" ON)
option(ARCHI_BUILD_TESTS "Build the tests" ON)
option(ARCHI_BUILD_BENCHMARKS "Build the benchmarks with the tests (archi-bench, archi-console-bench)" ON)
option(ARCHI_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
set(ARCHI_SANITIZE "" CACHE STRING "Sanitizers for the whole build: address,undefined or thread")

if(ARCHI_SANITIZE)
  add_compile_options(-fsanitize=${ARCHI_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ARCHI_SANITIZE})
endif()

add_library(archi_warnings INTERFACE)
target_compile_options(archi_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${ARCHI_WERROR}>:-Werror>)

include(GNUInstallDirs)
# Every program lands in <build>/bin, as it will in /usr/bin: the console finds the core
# next to itself, the tests find the programs in one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

add_subdirectory(shared)
add_subdirectory(rtcore)
add_subdirectory(app)
add_subdirectory(packaging)
if(ARCHI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ARCHI_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
