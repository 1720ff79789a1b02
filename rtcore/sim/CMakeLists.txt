# archi-sim: the control law against the plant model, headless and faster than real time.
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3.10 REQUIRED)

add_executable(archi-sim main.cpp)
target_link_libraries(archi-sim PRIVATE archi_motion archi_program Boost::program_options
                      nlohmann_json::nlohmann_json archi_warnings)
install(TARGETS archi-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rtcore)
