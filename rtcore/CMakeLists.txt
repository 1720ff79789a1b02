# archi-rtcore (the real-time core) and archi-sim (the same control law against the plant
# model, faster than real time).
foreach(part comedi core sim)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
