find_package(Boost 1.74 REQUIRED)

archi_shared_library(protocol
  SOURCES core_state.cpp command.cpp sealed_area.cpp core_endpoint.cpp core_connection.cpp
          client.cpp program_feed.cpp telemetry_csv.cpp
  PUBLIC archi_trajectory Boost::headers Threads::Threads rt)
