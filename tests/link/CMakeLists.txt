rig_cmocka_test(test_link_frame test_link_frame.c LIBS rig_link LABELS unit)
rig_cmocka_test(test_link_server test_link_server.c LIBS rig_link rig_hal_sim m LABELS unit)

# The end-to-end test: link_harness (the runtime on simulated servos, served over a pty or a
# unix socket by the link server) driven by rig-link, its telemetry compared with rig-simulate.
add_executable(link_harness link_harness.cpp)
target_include_directories(link_harness PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(link_harness PRIVATE rig_host_common rig_link rig_port_linux)
rig_cxx_warnings(link_harness)
add_test(NAME test_link_e2e
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_link_e2e.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(test_link_e2e PROPERTIES LABELS "link")
