# archi-console (Qt6 + Qwt operator console) and archi-ctl (command-line client).
foreach(part console ctl)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
