# GoogleTest suites, one folder per area, all registered with CTest; benchmarks in bench/.
find_package(GTest REQUIRED)
include(GoogleTest)

# Every test carries one CTest label, so that CI (packaging/test.sh) runs the quick suite
# first and each sanitizer only where it can find something:
#   unit      one thread, no process of ours started (the default)
#   threads   in one process, with threads: the protocol, the core tick by tick
#   process   real archi-rtcore / archi-ctl processes, run one at a time
#   console   the console's window against a real core
# unit and threads run in parallel; ThreadSanitizer runs threads and process. A target
# archi_tests_<label> builds the tests of one label with the programs they start.
set_property(GLOBAL PROPERTY ARCHI_TEST_LABELS "")

# archi_add_test(NAME SOURCES... LIBS... [LABEL label] [PROPERTIES...]): one test executable,
# its cases in CTest.
function(archi_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main archi_warnings)
  target_compile_definitions(${name} PRIVATE ARCHI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             ARCHI_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # In a sanitizer build the product (the libraries, the core, archi-ctl) is built as the
  # preset says and UBSan instruments it; the test sources, which hold no loop that must keep
  # time, at -O1 and without UBSan: together a third of their compile time.
  if(ARCHI_SANITIZE)
    target_compile_options(${name} PRIVATE -O1)
  endif()
  if(ARCHI_SANITIZE MATCHES "undefined")
    target_compile_options(${name} PRIVATE -fno-sanitize=undefined)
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
