# FindQwt.cmake -- locate Qwt (6.x) built for Qt6.
#
# Qwt ships no CMake config, and its pkg-config file names Qt5 modules even
# for a Qt6 build, so this module looks for the header and library directly.
# Searched, in order:
#   * Qwt_ROOT / QWT_ROOT (CMake variable or environment variable)
#   * /usr/local/qwt-<ver>  where packaging/setup-deps.sh builds Qwt 6.3.0
#   * the standard locations, with Debian's libqwt-qt6-dev names
#     (library qwt-qt6, headers in /usr/include/qwt or /usr/include/qwt-qt6)
# Debian's Qt5 flavour (libqwt-qt5.so) is never picked.
#
# Call find_package(Qt6 REQUIRED COMPONENTS Widgets) first.
#
# Result variables:
#   Qwt_FOUND, Qwt_VERSION (from QWT_VERSION_STR in qwt_global.h)
#   Qwt_INCLUDE_DIR, Qwt_LIBRARY
#   Qwt_LIBRARY_DIR  directory of the library: add it to INSTALL_RPATH
#                    (or BUILD_RPATH) of executables that link Qwt::Qwt
#                    when it is not in the loader's default path
# Imported target:
#   Qwt::Qwt         shared library, links Qt6::Widgets

file(GLOB _qwt_local_prefixes LIST_DIRECTORIES true "/usr/local/qwt-6*")
list(SORT _qwt_local_prefixes ORDER DESCENDING)   # newest local build first

set(_qwt_hints ${Qwt_ROOT} $ENV{Qwt_ROOT} ${QWT_ROOT} $ENV{QWT_ROOT} ${_qwt_local_prefixes})

find_library(Qwt_LIBRARY
  NAMES qwt-qt6 qwt NAMES_PER_DIR
  HINTS ${_qwt_hints}
  PATH_SUFFIXES lib lib64
  DOC "Qwt library built against Qt6")

# Prefer the headers that sit next to the library found above, so a
# /usr/local build and a distribution package are never mixed.
set(_qwt_include_hints ${_qwt_hints})
if(Qwt_LIBRARY)
  get_filename_component(_qwt_libdir "${Qwt_LIBRARY}" DIRECTORY)
  get_filename_component(_qwt_prefix "${_qwt_libdir}" DIRECTORY)
  list(PREPEND _qwt_include_hints "${_qwt_prefix}")
endif()
find_path(Qwt_INCLUDE_DIR
  NAMES qwt_plot.h
  HINTS ${_qwt_include_hints}
  PATH_SUFFIXES include include/qwt-qt6 include/qwt6 include/qwt qwt-qt6 qwt
  DOC "Directory containing qwt_plot.h")

if(Qwt_INCLUDE_DIR AND EXISTS "${Qwt_INCLUDE_DIR}/qwt_global.h")
  file(STRINGS "${Qwt_INCLUDE_DIR}/qwt_global.h" _qwt_version_line
       REGEX "^#define[ \t]+QWT_VERSION_STR[ \t]+\"[^\"]+\"")
  string(REGEX REPLACE ".*\"([^\"]+)\".*" "\\1" Qwt_VERSION "${_qwt_version_line}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Qwt
  REQUIRED_VARS Qwt_LIBRARY Qwt_INCLUDE_DIR
  VERSION_VAR Qwt_VERSION)

if(Qwt_FOUND)
  get_filename_component(Qwt_LIBRARY_DIR "${Qwt_LIBRARY}" DIRECTORY)
  if(NOT TARGET Qwt::Qwt)
    add_library(Qwt::Qwt SHARED IMPORTED)
    set_target_properties(Qwt::Qwt PROPERTIES
      IMPORTED_LOCATION "${Qwt_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${Qwt_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES Qt6::Widgets
      # What Qwt's own qwt.prf defines for users of the shared library.
      INTERFACE_COMPILE_DEFINITIONS QWT_DLL)
  endif()
endif()

mark_as_advanced(Qwt_INCLUDE_DIR Qwt_LIBRARY)
unset(_qwt_local_prefixes)
unset(_qwt_hints)
unset(_qwt_include_hints)
unset(_qwt_libdir)
unset(_qwt_prefix)
unset(_qwt_version_line)
