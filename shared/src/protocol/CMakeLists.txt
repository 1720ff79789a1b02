find_package(Boost 1.74 REQUIRED)

add_library(archi_protocol STATIC
  core_state.cpp
  command.cpp
  sealed_area.cpp
  core_endpoint.cpp
  core_connection.cpp
  client.cpp
  program_feed.cpp
  telemetry_csv.cpp
)
add_library(archi::protocol ALIAS archi_protocol)
target_link_libraries(archi_protocol PUBLIC archi_model Boost::headers Threads::Threads rt
                      PRIVATE archi_warnings)
set_target_properties(archi_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
