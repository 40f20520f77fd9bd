rig_cmocka_test(test_closed_loop test_closed_loop.c LIBS rig_core rig_hal_sim m LABELS sim)

add_test(NAME test_paper_simulation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_paper_simulation.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(test_paper_simulation PROPERTIES LABELS "sim")
