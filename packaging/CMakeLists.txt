# Installation layout and the Debian package (cpack -G DEB in the build folder).
include(GNUInstallDirs)

foreach(_exe imutester imutester-cli imutester-sim)
  if(TARGET ${_exe})
    install(TARGETS ${_exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
# The datasheet specifications `imutester-cli report --spec NAME` reads (docs/specifications.md).
file(GLOB _specs ${PROJECT_SOURCE_DIR}/specs/*.json)
install(FILES ${_specs} DESTINATION ${CMAKE_INSTALL_DATADIR}/imutester/specs)
install(FILES io.github.imutester.IMUTester.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES io.github.imutester.IMUTester.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
install(FILES ${PROJECT_SOURCE_DIR}/resources/imutester.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
# The doc folder is named after the package (Debian Policy 12.3), not the project; it holds the
# machine-readable copyright file (Policy 12.5) and a compressed changelog.
set(_docdir ${CMAKE_INSTALL_DATADIR}/doc/imutester)
file(GLOB _docs ${PROJECT_SOURCE_DIR}/docs/*.md ${PROJECT_SOURCE_DIR}/docs/*.png)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${_docs} DESTINATION ${_docdir})
install(FILES copyright DESTINATION ${_docdir})
# Debian wants man pages and the changelog gzip-compressed (-n: no name or time stamp, so the
# package is reproducible). Compressed when configuring, so an install that builds only the
# programs (scripts/check-deb.sh) has them too.
find_program(GZIP_EXECUTABLE gzip)
if(GZIP_EXECUTABLE)
  set(_gz ${CMAKE_CURRENT_BINARY_DIR}/gz)
  file(MAKE_DIRECTORY ${_gz})
  set(_compressed)
  foreach(_source man/imutester.1 man/imutester-cli.1 man/imutester-sim.1 changelog.Debian)
    get_filename_component(_name ${_source} NAME)
    execute_process(COMMAND ${GZIP_EXECUTABLE} -9nc ${CMAKE_CURRENT_SOURCE_DIR}/${_source}
                    OUTPUT_FILE ${_gz}/${_name}.gz COMMAND_ERROR_IS_FATAL ANY)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_source})
  endforeach()
  install(FILES ${_gz}/imutester.1.gz ${_gz}/imutester-cli.1.gz ${_gz}/imutester-sim.1.gz
          DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  # A native package (no Debian revision): changelog.gz (Policy 12.7).
  install(FILES ${_gz}/changelog.Debian.gz DESTINATION ${_docdir} RENAME changelog.gz)
else()
  install(FILES man/imutester.1 man/imutester-cli.1 man/imutester-sim.1
          DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME imutester)
set(CPACK_PACKAGE_VENDOR "The IMUTester developers")
set(CPACK_PACKAGE_CONTACT "IMUTester developers <imutester@users.noreply.github.com>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Characterise inertial sensor noise with Allan deviation plots")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The extended description (CPack puts the summary before it and indents each line).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "IMUTester Desktop reads an IMUTester board (accelerometer, gyroscope and\nmagnetometer) over a USB serial port, or a recording, and draws live time\nseries and log-log Allan deviation plots with confidence intervals. It warns\nwhen a sensor is polled faster than it refreshes, fits the IEEE Std 952 noise\nterms in datasheet units and records every session to disk.")
set(CPACK_STRIP_FILES ON)
# No Homepage field: no site serves the project yet (issue 15).
# dpkg-shlibdeps derives the library packages from the binaries; only what it cannot see is
# named here (the platform plugin Qt loads at run time). Without shlibdeps the whole list is
# named instead -- never both, or every library appears twice in Depends.
set(_runtime_depends "qt6-qpa-plugins")
find_program(DPKG_SHLIBDEPS dpkg-shlibdeps)
if(DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "${_runtime_depends}")
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "libqt6core6 (>= 6.4), libqt6gui6 (>= 6.4), libqt6widgets6 (>= 6.4), libqt6printsupport6 (>= 6.4), libqt6svg6 (>= 6.4), libqt6concurrent6 (>= 6.4), libqcustomplot2.1-qt6, libserialport0, ${_runtime_depends}")
endif()
include(CPack)

# Checks of the files a desktop installs, run with the test suite.
find_program(DESKTOP_FILE_VALIDATE desktop-file-validate)
find_program(APPSTREAMCLI appstreamcli)
if(DESKTOP_FILE_VALIDATE)
  add_test(NAME desktop_file_validate
           COMMAND ${DESKTOP_FILE_VALIDATE} ${CMAKE_CURRENT_SOURCE_DIR}/io.github.imutester.IMUTester.desktop)
  set_tests_properties(desktop_file_validate PROPERTIES LABELS packaging)
endif()
if(APPSTREAMCLI)
  add_test(NAME appstream_validate
           COMMAND ${APPSTREAMCLI} validate --no-net --explain
                   ${CMAKE_CURRENT_SOURCE_DIR}/io.github.imutester.IMUTester.metainfo.xml)
  set_tests_properties(appstream_validate PROPERTIES LABELS packaging)
endif()
