# Planner tests and benchmarks (issue 3).
foreach(name kinematics corner corner_g2 task_refusals time_law time_optimal jerk_law paper_task servo_model property
             velocity_limits defaults_and_limits streamed_samples)
  rig_cmocka_test(test_planner_${name} test_${name}.cpp LIBS rig_planner LABELS planner)
  # As for rig_planner: Eigen at -O0 would put the suite over its time budget.
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_options(test_planner_${name} PRIVATE -O1)
  endif()
endforeach()
target_compile_definitions(test_planner_paper_task PRIVATE RIG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# The command-line tool on the example task: plans and writes its four files (exit 0); a
# task that cannot be read, or breaks a rule, is refused with exit 1 exactly (not 2, "written
# but breaks its limits"), names file, line and field, and writes nothing (tests/host/refuses.sh).
add_test(NAME test_planner_cli_paper_task
  COMMAND rig-plan ${PROJECT_SOURCE_DIR}/examples/paper_task.toml
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/cli-paper)
add_test(NAME test_planner_cli_refuses_missing_file
  COMMAND ${PROJECT_SOURCE_DIR}/tests/host/refuses.sh 1 "no-such-task.toml: cannot open the task file"
          ${CMAKE_CURRENT_BINARY_DIR}/cli-missing/out
          $<TARGET_FILE:rig-plan> ${CMAKE_CURRENT_BINARY_DIR}/no-such-task.toml
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/cli-missing/out)
file(READ ${PROJECT_SOURCE_DIR}/examples/paper_task.toml _paper_task)
string(REPLACE "allowance = 0.004" "allowance = -0.004" _bad_task "${_paper_task}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad_task.toml "${_bad_task}")
add_test(NAME test_planner_cli_refuses_bad_task
  COMMAND ${PROJECT_SOURCE_DIR}/tests/host/refuses.sh 1 "bad_task.toml:[0-9]+: motion.allowance: must be positive"
          ${CMAKE_CURRENT_BINARY_DIR}/cli-bad/out
          $<TARGET_FILE:rig-plan> ${CMAKE_CURRENT_BINARY_DIR}/bad_task.toml
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/cli-bad/out)
# A plan of more samples than --max-samples (the paper task needs 1559): refused before
# sampling, and nothing written.
add_test(NAME test_planner_cli_refuses_too_many_samples
  COMMAND ${PROJECT_SOURCE_DIR}/tests/host/refuses.sh 1 "max-samples"
          ${CMAKE_CURRENT_BINARY_DIR}/cli-too-many/out
          $<TARGET_FILE:rig-plan> ${PROJECT_SOURCE_DIR}/examples/paper_task.toml --max-samples 1000
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/cli-too-many/out)
set_tests_properties(test_planner_cli_paper_task test_planner_cli_refuses_missing_file
  test_planner_cli_refuses_bad_task test_planner_cli_refuses_too_many_samples PROPERTIES LABELS planner)

add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../bench ${CMAKE_CURRENT_BINARY_DIR}/bench)
