find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3.10 REQUIRED)

add_executable(archi-ctl main.cpp recorder.cpp report.cpp)
target_link_libraries(archi-ctl PRIVATE archi_protocol Boost::program_options nlohmann_json::nlohmann_json
                                        archi_warnings)
install(TARGETS archi-ctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rtcore)
