find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3.10 REQUIRED)

add_executable(archi-ctl main.cpp fastest_move.cpp motion_wait.cpp recorder.cpp report.cpp run_program.cpp
                         run_progress.cpp program_text.cpp)
target_link_libraries(archi-ctl PRIVATE archi_protocol archi_program Boost::program_options nlohmann_json::nlohmann_json
                                        archi_warnings)
install(TARGETS archi-ctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rtcore)
