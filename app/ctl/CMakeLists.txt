find_package(Boost 1.74 REQUIRED COMPONENTS program_options)

add_executable(archi-ctl main.cpp recorder.cpp report.cpp)
target_link_libraries(archi-ctl PRIVATE archi_protocol Boost::program_options archi_warnings)
install(TARGETS archi-ctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT rtcore)
