# archi-console: the Qt6 Widgets + Qwt operator console. The widgets live in
# archi_console_ui so that the tests drive the same code; main.cpp only starts it.
find_package(Qt6 REQUIRED COMPONENTS Widgets Concurrent)
find_package(Qwt 6.3 REQUIRED)

add_library(archi_console_ui STATIC
  sample_ring.cpp
  min_max_decimation.cpp
  strip_chart.cpp
  live_plots.cpp
  force_gauges.cpp
  workspace_map.cpp
  feed_limits.cpp
  feed_along_path.cpp
  backplot_path.cpp
  checked_program.cpp
  program_feed_limits.cpp
  path_margins.cpp
  program_feed_plot.cpp
  mechanism_view.cpp
  machine_link.cpp
  core_launcher.cpp
  jog_controller.cpp
  jog_panel.cpp
  move_planner.cpp
  program_text.cpp
  program_view.cpp
  program_panel.cpp
  strategy_panel.cpp
  state_bar.cpp
  drive_lamps.cpp
  live_text.cpp
  work_offset_bar.cpp
  telemetry_recorder.cpp
  comparison_runner.cpp
  comparison_view.cpp
  main_window.cpp
  script.cpp
  demo_script.cpp
  console_app.cpp
  console.qrc
)
set_target_properties(archi_console_ui PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(archi_console_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(archi_console_ui PUBLIC Qt6::Widgets Qt6::Concurrent Qwt::Qwt archi_protocol archi_motion
                                              archi_program archi_model
                                       PRIVATE archi_warnings)
target_compile_definitions(archi_console_ui PRIVATE ARCHI_VERSION="${PROJECT_VERSION}")

add_executable(archi-console main.cpp)
target_link_libraries(archi-console PRIVATE archi_console_ui archi_warnings)
# Qwt is found outside the loader's path (/usr/local/qwt-6.3.0): remember where.
set_target_properties(archi-console PROPERTIES BUILD_RPATH "${Qwt_LIBRARY_DIR}"
                                               INSTALL_RPATH "${Qwt_LIBRARY_DIR}")
install(TARGETS archi-console RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT console)
