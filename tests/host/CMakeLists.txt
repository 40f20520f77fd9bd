rig_cmocka_test(test_device_file test_device_file.cpp LIBS rig_host_common LABELS unit)
target_compile_definitions(test_device_file PRIVATE RIG_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")

add_test(NAME test_rig_play
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_rig_play.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(test_rig_play PROPERTIES LABELS "sim")

add_test(NAME test_rig_td COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_rig_td.sh ${CMAKE_BINARY_DIR})
set_tests_properties(test_rig_td PROPERTIES LABELS "unit")
