# archi-sim: the control law against the plant model, headless and faster than real time.
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

add_executable(archi-sim main.cpp)
target_link_libraries(archi-sim PRIVATE archi_motion Boost::program_options archi_warnings)
install(TARGETS archi-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rtcore)
