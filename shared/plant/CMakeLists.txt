archi_shared_library(plant SOURCES plant.cpp simulated_drives.cpp PUBLIC archi_config)
