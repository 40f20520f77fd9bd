# The README's two commands (and its examples) in a bare Debian 12 root: fresh_debian.sh.
# Label `fresh`; not part of the suite (it needs root, the Debian mirror and about an hour), so
# it exists only when configured with -DRIG_FRESH_TEST=ON (README.md, "The two commands").
option(RIG_FRESH_TEST "Add the test that runs the README in a bare Debian 12 root (root, network, ~1 h)" OFF)
if(RIG_FRESH_TEST)
  add_test(NAME fresh_debian12
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fresh_debian.sh ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/fresh)
  set_tests_properties(fresh_debian12 PROPERTIES LABELS fresh TIMEOUT 10800 RUN_SERIAL TRUE)
endif()
