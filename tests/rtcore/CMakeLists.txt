# The shared-memory protocol, the core's state machine tick by tick, its allocation-free loop,
# and real archi-rtcore / archi-ctl processes on real shared memory (archi-ctl record included).
archi_add_test(rtcore_protocol_test SOURCES protocol_test.cpp telemetry_csv_test.cpp LIBS archi_protocol
               LABEL threads)
archi_add_test(rtcore_core_test SOURCES core_test.cpp core_safety_test.cpp strategy_change_test.cpp loop_statistics_test.cpp work_offsets_core_test.cpp spindle_core_test.cpp streaming_core_test.cpp
               degraded_stop_check_test.cpp LIBS archi_core archi_program
               LABEL threads)
target_include_directories(rtcore_core_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/program)
# The parts of the core's tick alone, fed plain inputs.
archi_add_test(rtcore_core_parts_test SOURCES supervisor_test.cpp client_watch_test.cpp publisher_test.cpp
               trajectory_follower_test.cpp command_gate_test.cpp plan_exchange_test.cpp
               home_references_test.cpp homing_sequence_test.cpp program_queue_test.cpp
               degraded_stop_state_test.cpp state_machine_test.cpp jog_motion_test.cpp
               spindle_output_test.cpp operator_feed_test.cpp core_clock_test.cpp
               work_offset_keeper_test.cpp
               LIBS archi_core)
archi_add_test(rtcore_work_offset_store_test SOURCES work_offset_store_test.cpp LIBS archi_core)
# It replaces malloc to count allocations: a sanitizer runtime owns malloc, so not with ARCHI_SANITIZE.
if(NOT ARCHI_SANITIZE)
  archi_add_test(rtcore_alloc_test SOURCES alloc_free_test.cpp LIBS archi_core archi_comedi_backend archi_sim_board)
endif()
archi_add_test(rtcore_process_test SOURCES process_test.cpp recording_test.cpp LIBS archi_core
               LABEL process PROPERTIES RUN_SERIAL TRUE TIMEOUT 240)
find_package(nlohmann_json 3.10 REQUIRED)
target_link_libraries(rtcore_process_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(rtcore_process_test archi-rtcore archi-ctl)
archi_add_test(rtcore_work_offsets_process_test SOURCES work_offsets_process_test.cpp LIBS archi_protocol
               LABEL process PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
target_link_libraries(rtcore_work_offsets_process_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(rtcore_work_offsets_process_test archi-rtcore archi-ctl)

# The Comedi backend: its conversions and configuration, then real cores on the simulated board.
archi_add_test(rtcore_comedi_calibration_test SOURCES comedi_calibration_test.cpp LIBS archi_config)
target_include_directories(rtcore_comedi_calibration_test PRIVATE ${PROJECT_SOURCE_DIR}/rtcore/comedi)
archi_add_test(rtcore_comedi_sim_test SOURCES comedi_sim_test.cpp degraded_stop_test.cpp
               LIBS archi_protocol archi_model
               LABEL process PROPERTIES RUN_SERIAL TRUE TIMEOUT 400)
target_link_libraries(rtcore_comedi_sim_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(rtcore_comedi_sim_test archi-rtcore archi-rtcore-comedi-sim archi-ctl)

archi_add_test(rtcore_continuous_path_test SOURCES continuous_path_run_test.cpp
               LIBS archi_core archi_program LABEL process PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)
target_include_directories(rtcore_continuous_path_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/program)
add_dependencies(rtcore_continuous_path_test archi-rtcore)

# archi-ctl run: programs loaded, followed, refused and interrupted from a shell.
archi_add_test(rtcore_run_test SOURCES run_program_test.cpp LIBS archi_protocol
               LABEL process PROPERTIES RUN_SERIAL TRUE TIMEOUT 240)
add_dependencies(rtcore_run_test archi-rtcore archi-ctl)
# Programs longer than the core's queue, streamed: archi-ctl run of 10⁵ segments, a slow client.
archi_add_test(rtcore_streamed_run_test SOURCES streamed_run_test.cpp LIBS archi_protocol archi_program
               LABEL process PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
target_include_directories(rtcore_streamed_run_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/program)
add_dependencies(rtcore_streamed_run_test archi-rtcore archi-ctl)
