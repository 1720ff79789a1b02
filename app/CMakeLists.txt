# archi-ctl (command-line client, always built) and archi-console (Qt6 + Qwt operator
# console, ARCHI_BUILD_CONSOLE).
add_subdirectory(ctl)
if(ARCHI_BUILD_CONSOLE)
  add_subdirectory(console)
endif()
