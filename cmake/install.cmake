# `cmake --install`, the CMake package another project finds with find_package(rig), and the
# Debian package CPack makes (docs/dependencies.md, "Install and packaging").
#
#   bin/                        the programs (RIG_PROGRAMS)
#   include/rig/                the C headers of the installed libraries, one flat directory
#   lib/                        the C libraries (static), exported as rig::<name>
#   lib/cmake/rig/              rigConfig.cmake, rigConfigVersion.cmake, rigTargets.cmake
#   share/rig/                  README.md, docs/, examples/, rig-drive-sim.eds
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS ${RIG_PROGRAMS} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The C libraries a consumer links: the taught-data reader and writer, the runtime core, the
# HAL interface and its simulated, CAN (CiA 402 over SocketCAN) back-ends, the serial link and
# the device record. (The Comedi back-end is left out: it would tie the package to where
# comedilib lies on the machine that built it.)
set(RIG_LIBRARIES rig_hal rig_taught_data rig_core rig_hal_sim rig_canopen rig_hal_socketcan
    rig_link rig_device_record)
set(_header_dirs firmware/taught_data firmware/core firmware/link firmware/device_record hal
    hal/sim hal/socketcan)

# The libraries name their header directories in the source tree; installed, the headers are
# all in include/rig. Each such directory is kept for the build only, and include/rig added.
foreach(lib ${RIG_LIBRARIES})
  get_target_property(_dirs ${lib} INTERFACE_INCLUDE_DIRECTORIES)
  set(_wrapped "")
  if(NOT _dirs) # none of its own (it has its dependencies')
    set(_dirs "")
  endif()
  foreach(dir ${_dirs})
    list(APPEND _wrapped "$<BUILD_INTERFACE:${dir}>")
  endforeach()
  set_target_properties(${lib} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES
    "${_wrapped};$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/rig>")
endforeach()

install(TARGETS ${RIG_LIBRARIES} EXPORT rigTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(dir ${_header_dirs})
  file(GLOB _headers ${PROJECT_SOURCE_DIR}/${dir}/*.h)
  install(FILES ${_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/rig)
endforeach()

set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/rig)
install(EXPORT rigTargets NAMESPACE rig:: DESTINATION ${_cmake_dir})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/rigConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/rigConfig.cmake INSTALL_DESTINATION ${_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rigConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rigConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/rigConfigVersion.cmake DESTINATION ${_cmake_dir})

set(_share ${CMAKE_INSTALL_DATADIR}/rig)
install(FILES README.md docs/rig-drive-sim.eds DESTINATION ${_share})
install(DIRECTORY docs/ DESTINATION ${_share}/docs)
install(DIRECTORY examples/ DESTINATION ${_share}/examples)

# cpack -G DEB in the build directory: rig_<version>_<arch>.deb, installing under /usr.
set(CPACK_PACKAGE_NAME rig)
set(CPACK_PACKAGE_VENDOR "rig")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "reference input generator for industrial robot arms: planner, runtime, HALs")
set(CPACK_PACKAGE_CONTACT "rig maintainers")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The shared libraries the programs link (libstdc++, libcomedi0, ...), found by
# dpkg-shlibdeps (dpkg-dev, which build-essential brings).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)
