# GLPK (Debian: libglpk-dev), the linear-programming reference of the model's tests and the
# peer of its benchmark; nothing the programs link. Included by tests/model and tests/bench.
if(NOT TARGET GLPK::glpk)
  find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED DOC "Directory of glpk.h (apt install libglpk-dev)")
  find_library(GLPK_LIBRARY glpk REQUIRED DOC "GLPK library (apt install libglpk-dev)")
  add_library(GLPK::glpk UNKNOWN IMPORTED GLOBAL)
  set_target_properties(GLPK::glpk PROPERTIES IMPORTED_LOCATION "${GLPK_LIBRARY}"
                                              INTERFACE_INCLUDE_DIRECTORIES "${GLPK_INCLUDE_DIR}")
endif()
