# The install and the Debian package (cmake/install.cmake). Label `install`.
if(RIG_SANITIZE)
  # The installed libraries are built with the sanitizers; the consumer must link their runtime.
  set(_consumer_flags "-fsanitize=address,undefined")
else()
  set(_consumer_flags "")
endif()
add_test(NAME install_destdir
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/destdir-test "${_consumer_flags}")
add_test(NAME install_package_deb
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_package.sh ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/package-test)
# Both install the build tree (one into a DESTDIR, one into CPack's staging): one at a time.
set_tests_properties(install_destdir install_package_deb PROPERTIES LABELS install
  RESOURCE_LOCK rig_install)
