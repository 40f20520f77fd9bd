rig_cmocka_test(test_closed_loop test_closed_loop.c LIBS rig_core rig_hal_sim m LABELS sim)

add_test(NAME test_paper_simulation
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_paper_simulation.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(test_paper_simulation PROPERTIES LABELS "sim")

# Every way a motion ends, on the paper's plan and one at 1 m/s (planned here by rig-plan).
set(RIG_ENDINGS_DIR ${CMAKE_CURRENT_BINARY_DIR}/motion_endings)
add_test(NAME motion_endings_plans
         COMMAND ${CMAKE_COMMAND} -DRIG_PLAN=$<TARGET_FILE:rig-plan> -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DOUT=${RIG_ENDINGS_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/plan_motion_endings.cmake)
set_tests_properties(motion_endings_plans PROPERTIES FIXTURES_SETUP motion_endings LABELS "sim")
add_executable(test_motion_endings test_motion_endings.cpp)
target_include_directories(test_motion_endings PRIVATE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(test_motion_endings PRIVATE rig_simulation rig_planner ${CMOCKA_LIBRARY})
rig_cxx_warnings(test_motion_endings)
add_test(NAME test_motion_endings COMMAND test_motion_endings
         ${PROJECT_SOURCE_DIR}/examples/paper_task.toml ${RIG_ENDINGS_DIR}/paper/plan.rtd
         ${RIG_ENDINGS_DIR}/fast/plan.rtd ${PROJECT_SOURCE_DIR}/examples/paper_device.toml)
set_tests_properties(test_motion_endings PROPERTIES FIXTURES_REQUIRED motion_endings LABELS "sim")

# The runtime's numerics (float32 filter state and volts) against a double-precision reference
# of eq. (15) and the servo of eq. (4), on the same two plans.
add_test(NAME double_reference
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_double_reference.py --build ${CMAKE_BINARY_DIR}
                 ${RIG_ENDINGS_DIR}/paper/plan.rtd ${RIG_ENDINGS_DIR}/fast/plan.rtd)
set_tests_properties(double_reference PROPERTIES FIXTURES_REQUIRED motion_endings LABELS "sim")
