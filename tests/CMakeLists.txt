# GoogleTest suites, one folder per area, all registered with CTest; benchmarks in bench/.
find_package(GTest REQUIRED)
include(GoogleTest)

# Every test carries one CTest label, so that CI (packaging/test.sh) runs the quick suite
# first and each sanitizer only where it can find something:
#   unit         one thread, no process of ours started (the default)
#   threads      in one process, with threads: the protocol, the core tick by tick
#   process      real archi-rtcore / archi-ctl processes, run one at a time
#   reliability  real processes too: faults, bad input, ownership, stopping, the soak; the
#                ones `packaging/reliability.sh sanitizers-full` also runs under each sanitizer
#   console      the console's window against a real core
# unit and threads run in parallel. A target archi_tests_<label> builds the tests of one
# label with the programs they start.
set_property(GLOBAL PROPERTY ARCHI_TEST_LABELS "")

# The compile options of every test source. In a sanitizer build the product (the libraries,
# the core, archi-ctl) is built as the preset says and UBSan instruments it; the test sources,
# which hold no loop that must keep time, at -O1 and without UBSan: together a third of their
# compile time.
function(archi_test_compile_options target)
  target_link_libraries(${target} PRIVATE GTest::gtest archi_warnings)
  target_compile_definitions(${target} PRIVATE ARCHI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                               ARCHI_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(ARCHI_SANITIZE)
    target_compile_options(${target} PRIVATE -O1)
  endif()
  # GCC 12 sees out-of-bounds copies inside std::string's operator+ that cannot happen (GCC
  # bug 105651), in the tests' paths built from ARCHI_SOURCE_DIR: whether it does depends on
  # the length of the directory the tree was checked out in.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-array-bounds -Wno-stringop-overflow
                                             -Wno-stringop-overread)
  endif()
  if(ARCHI_SANITIZE MATCHES "undefined")
    target_compile_options(${target} PRIVATE -fno-sanitize=undefined)
  endif()
endfunction()

# archi_test_headers(NAME HEADERS... [LIBS...]): the headers most tests include, precompiled
# once for the tests built with `PCH NAME` (GoogleTest and Eigen halve the compile time of a
# typical test source). Those tests must be compiled as NAME is, which archi_add_test sees to.
function(archi_test_headers name)
  cmake_parse_arguments(ARG "" "" "HEADERS;LIBS" ${ARGN})
  add_library(${name} OBJECT ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/test_headers.cpp)
  archi_test_compile_options(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_precompile_headers(${name} PRIVATE ${ARG_HEADERS})
endfunction()
archi_test_headers(archi_test_headers
  HEADERS <gtest/gtest.h> <Eigen/Dense> <algorithm> <cmath> <string> <vector>
  LIBS Eigen3::Eigen)

# archi_add_test(NAME SOURCES... LIBS... [LABEL label] [PCH headers] [PROPERTIES...]): one
# test executable, its cases in CTest, with the precompiled headers `headers`
# (archi_test_headers unless given; NONE for none).
function(archi_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;PCH" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(NOT ARG_PCH)
    set(ARG_PCH archi_test_headers)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  archi_test_compile_options(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  if(NOT ARG_PCH STREQUAL "NONE")
    target_precompile_headers(${name} REUSE_FROM ${ARG_PCH})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${ARG_LABEL} ${ARG_PROPERTIES})
  archi_label_target(${name} ${ARG_LABEL})
endfunction()

# archi_label_target(TARGET LABEL): TARGET is built by archi_tests_<LABEL>.
function(archi_label_target target label)
  set_property(GLOBAL APPEND PROPERTY ARCHI_TEST_LABELS ${label})
  set_property(GLOBAL APPEND PROPERTY ARCHI_TESTS_${label} ${target})
endfunction()

set(areas model motion program rtcore console reliability)
if(ARCHI_BUILD_BENCHMARKS)
  list(APPEND areas bench)
endif()
foreach(area IN LISTS areas)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

get_property(labels GLOBAL PROPERTY ARCHI_TEST_LABELS)
list(REMOVE_DUPLICATES labels)
foreach(label IN LISTS labels)
  get_property(targets GLOBAL PROPERTY ARCHI_TESTS_${label})
  add_custom_target(archi_tests_${label} DEPENDS ${targets})
endforeach()
