# Installation layout (FHS) and the Debian packages, built with `cpack -G DEB` from a build
# folder (packaging/build-debs.sh). Two packages:
#   archi-rtcore   the real-time core, archi-ctl, archi-sim, /etc/archi/archi.toml, the
#                  systemd unit and the `archi` group
#   archi-console  the operator console (needs a core: depends on archi-rtcore), its desktop
#                  entry, icon and example programs
# Two because a machine PC runs the core as a service and may have no display, while an
# operator's station needs the console and its Qt stack.

set(ARCHI_DATADIR ${CMAKE_INSTALL_DATADIR}/archi)

# --- archi-rtcore ---------------------------------------------------------------------------
install(FILES ${PROJECT_SOURCE_DIR}/resources/archi.toml
        DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/archi COMPONENT rtcore)
install(FILES ${PROJECT_SOURCE_DIR}/resources/archi.toml DESTINATION ${ARCHI_DATADIR} COMPONENT rtcore)
install(FILES archi-rtcore.service DESTINATION lib/systemd/system COMPONENT rtcore)
install(FILES archi.sysusers DESTINATION lib/sysusers.d RENAME archi.conf COMPONENT rtcore)
install(FILES archi-rtcore.default DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/default
        RENAME archi-rtcore COMPONENT rtcore)

# --- archi-console --------------------------------------------------------------------------
if(TARGET archi-console)
  install(FILES archi-console.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications COMPONENT console)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/icons/archi-console.svg
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps COMPONENT console OPTIONAL)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/icons/archi-console.png
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/128x128/apps COMPONENT console OPTIONAL)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/programs/ DESTINATION ${ARCHI_DATADIR}/programs
          COMPONENT console FILES_MATCHING PATTERN "*.ngc")
  # Debian 12 has no Qwt for Qt6: where the console links the one packaging/setup-deps.sh
  # built under /usr/local, the package carries it privately, found through the console's
  # RUNPATH. Where the system has libqwt-qt6 the package depends on it instead (shlibdeps).
  find_package(Qwt 6.3 REQUIRED)
  if(Qwt_LIBRARY MATCHES "^/usr/local/")
    set(_private ${CMAKE_INSTALL_LIBDIR}/archi-console)
    file(GLOB _qwt_files "${Qwt_LIBRARY_DIR}/libqwt.so.6*")
    install(FILES ${_qwt_files} DESTINATION ${_private} COMPONENT console)
    set_target_properties(archi-console PROPERTIES INSTALL_RPATH ${CMAKE_INSTALL_PREFIX}/${_private})
    set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${Qwt_LIBRARY_DIR})
  endif()
endif()

# --- man pages from --help (help2man), one per program ---------------------------------------
find_program(HELP2MAN help2man)
if(HELP2MAN)
  set(_man_pages "")
  foreach(program archi-rtcore archi-ctl archi-sim archi-console)
    if(NOT TARGET ${program})
      continue()
    endif()
    set(page ${CMAKE_CURRENT_BINARY_DIR}/man/${program}.1.gz)
    add_custom_command(
      OUTPUT ${page}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/man
      COMMAND ${CMAKE_COMMAND} -E env QT_QPA_PLATFORM=offscreen
              ${HELP2MAN} --no-info --no-discard-stderr --version-string=${PROJECT_VERSION}
              --name=${program} --output=${CMAKE_CURRENT_BINARY_DIR}/man/${program}.1 $<TARGET_FILE:${program}>
      COMMAND gzip -9nf ${CMAKE_CURRENT_BINARY_DIR}/man/${program}.1
      DEPENDS ${program}
      COMMENT "man page of ${program}")
    list(APPEND _man_pages ${page})
    if(program STREQUAL "archi-console")
      install(FILES ${page} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT console)
    else()
      install(FILES ${page} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT rtcore)
    endif()
  endforeach()
  add_custom_target(archi-man-pages ALL DEPENDS ${_man_pages})
endif()

# --- Debian packages -----------------------------------------------------------------------
# Debian wants a copyright file and a compressed changelog in each package's doc folder.
set(_changelog ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz)
add_custom_command(OUTPUT ${_changelog}
  COMMAND gzip -9nc ${CMAKE_CURRENT_SOURCE_DIR}/debian/changelog > ${_changelog}
  DEPENDS debian/changelog)
add_custom_target(archi-changelog ALL DEPENDS ${_changelog})
foreach(component rtcore console)
  install(FILES debian/copyright ${_changelog} DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/archi-${component}
          COMPONENT ${component})
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME archi)
set(CPACK_PACKAGE_VENDOR "ARCHI control station developers")
set(CPACK_PACKAGE_CONTACT "ARCHI control station developers <archi-team@example.org>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS OFF)
set(CPACK_DEBIAN_RTCORE_PACKAGE_NAME archi-rtcore)
set(CPACK_DEBIAN_RTCORE_DESCRIPTION "ARCHI real-time control core
 The 2 kHz SCHED_FIFO control loop of the ARCHI over-actuated parallel robot:
 trajectory or jog setpoint, Cartesian PD, force distribution (two-arm like,
 minimum Euclidean norm, minimum infinity norm), limits and drive I/O, with a
 built-in simulated plant, and a Comedi backend for DAQ boards (analog force
 commands, encoder counters, amplifier enable, charge pump, limit and home
 switches, e-stop chain) with a simulated board to test it (--plant comedi-sim).
 Also archi-ctl (command-line client) and archi-sim (the control law against the
 plant model, faster than real time).")
# libcomedi0 is also found by shlibdeps (archi-rtcore links it); named here so that the
# dependency holds even where shlibdeps is switched off.
set(CPACK_DEBIAN_RTCORE_PACKAGE_DEPENDS "systemd | systemd-standalone-sysusers, libcomedi0")
set(CPACK_DEBIAN_RTCORE_PACKAGE_CONTROL_EXTRA
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/archi-rtcore/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/archi-rtcore/prerm
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/archi-rtcore/postrm
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/archi-rtcore/conffiles)
set(CPACK_DEBIAN_RTCORE_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_CONSOLE_PACKAGE_NAME archi-console)
set(CPACK_DEBIAN_CONSOLE_DESCRIPTION "ARCHI operator console
 Qt6 and Qwt operator console of the ARCHI over-actuated parallel robot: jog,
 plan and run machining moves (G-code), choose the force distribution strategy
 and watch live drive forces and tracking errors, strategies compared side by
 side. Talks to archi-rtcore through shared memory.")
set(CPACK_DEBIAN_CONSOLE_PACKAGE_DEPENDS "archi-rtcore (= ${PROJECT_VERSION})")
set(CPACK_COMPONENTS_ALL rtcore console)
include(CPack)
