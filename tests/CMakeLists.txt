# GoogleTest suites, one folder per area, all registered with CTest; benchmarks in bench/.
find_package(GTest REQUIRED)
include(GoogleTest)

# archi_add_test(NAME sources... LIBS libs...): one test executable, its cases in CTest.
function(archi_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main archi_warnings)
  target_compile_definitions(${name} PRIVATE ARCHI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             ARCHI_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${ARG_PROPERTIES})
endfunction()

foreach(area model motion program rtcore console bench reliability)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
