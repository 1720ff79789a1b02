# The console: its pieces on their own, then the whole window against a real archi-rtcore
# with the simulated plant (a child process per test, with a shared-memory name of its own).
if(NOT ARCHI_BUILD_CONSOLE OR NOT TARGET archi_console_ui)
  return()
endif()
find_package(Qt6 REQUIRED COMPONENTS Gui Test)
archi_test_headers(archi_console_test_headers
  HEADERS <gtest/gtest.h> <Eigen/Dense> <QApplication> <QPushButton> <QString> <QTimer>
          <QWidget> <qwt_plot.h> <algorithm> <cmath> <string> <vector>
  LIBS archi_console_ui)

archi_add_test(archi_console_unit_tests
  SOURCES decimation_test.cpp workspace_map_test.cpp live_plots_test.cpp path_margins_test.cpp
          backplot_path_test.cpp
          repaint_test.cpp machine_readouts_test.cpp background_checks_test.cpp
  LIBS archi_console_ui
  PCH archi_console_test_headers
  PROPERTIES ENVIRONMENT QT_QPA_PLATFORM=offscreen)

archi_add_test(archi_console_tests
  SOURCES core_under_test.cpp console_core_test.cpp console_safety_test.cpp console_homing_test.cpp
          console_backplot_test.cpp console_work_offsets_test.cpp console_streaming_test.cpp
  LIBS archi_console_ui Qt6::Test
  PCH archi_console_test_headers
  LABEL console
  PROPERTIES ENVIRONMENT QT_QPA_PLATFORM=offscreen)
target_compile_definitions(archi_console_tests PRIVATE ARCHI_RTCORE="$<TARGET_FILE:archi-rtcore>")
target_include_directories(archi_console_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/rtcore
                           ${PROJECT_SOURCE_DIR}/tests/program)
add_dependencies(archi_console_tests archi-rtcore archi-rtcore-comedi-sim)

archi_add_test(archi_console_program_tests
  SOURCES console_program_test.cpp
  LIBS Qt6::Gui
  PCH NONE
  LABEL console
  PROPERTIES ENVIRONMENT QT_QPA_PLATFORM=offscreen)
target_compile_definitions(archi_console_program_tests PRIVATE
  ARCHI_CONSOLE="$<TARGET_FILE:archi-console>" ARCHI_RTCORE="$<TARGET_FILE:archi-rtcore>")
add_dependencies(archi_console_program_tests archi-console archi-rtcore)

archi_add_test(archi_console_fastest_tests
  SOURCES core_under_test.cpp console_fastest_test.cpp
  LIBS archi_console_ui Qt6::Test
  PCH archi_console_test_headers
  LABEL console
  PROPERTIES ENVIRONMENT QT_QPA_PLATFORM=offscreen)
target_compile_definitions(archi_console_fastest_tests PRIVATE ARCHI_RTCORE="$<TARGET_FILE:archi-rtcore>")
add_dependencies(archi_console_fastest_tests archi-rtcore)

archi_add_test(archi_console_program_feed_tests
  SOURCES console_program_feed_test.cpp
  LIBS archi_console_ui
  PCH archi_console_test_headers
  LABEL console
  PROPERTIES ENVIRONMENT QT_QPA_PLATFORM=offscreen)
