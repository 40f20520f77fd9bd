# The G-code front end (issue 14): the reader's refusals, programs planned and read back, what
# CAM posts write (review 8b), and
# rig-plan on the example program.
foreach(name refusals programs posts)
  rig_cmocka_test(test_gcode_${name} test_gcode_${name}.cpp LIBS rig_planner LABELS gcode)
  target_include_directories(test_gcode_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner)
  target_compile_definitions(test_gcode_${name} PRIVATE
    RIG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
  # As for rig_planner: Eigen at -O0 would put the suite over its time budget.
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_options(test_gcode_${name} PRIVATE -O1)
  endif()
endforeach()
# The programs test is the planner's per-segment v_a and per-corner rho at work.
set_tests_properties(test_gcode_programs PROPERTIES LABELS "gcode;planner")

# The events in the closed loop: the runtime's telemetry on the simulated servos.
rig_cmocka_test(test_gcode_events_sim test_gcode_events_sim.cpp
  LIBS rig_simulation rig_planner LABELS gcode)
target_include_directories(test_gcode_events_sim PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner)
target_compile_definitions(test_gcode_events_sim PRIVATE
  RIG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# The runtime's event cursor (firmware/core/rig_events.h).
rig_cmocka_test(test_rig_events test_rig_events.c LIBS rig_core LABELS "gcode;unit")

# Taught data version 3: the event track the programs' M3/M5 ... are written into.
rig_cmocka_test(test_gcode_event_track test_event_track.c LIBS rig_taught_data LABELS gcode)

# rig-plan PROGRAM --robot ROBOT: the example plans and writes its files (exit 0); a program
# with an arc is refused (exit 1 exactly), naming file and line, and writes nothing
# (tests/host/refuses.sh).
add_test(NAME test_gcode_cli_example
  COMMAND rig-plan ${PROJECT_SOURCE_DIR}/examples/bead.ngc
          --robot ${PROJECT_SOURCE_DIR}/examples/dispense_cell.toml
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/cli-bead)
file(READ ${PROJECT_SOURCE_DIR}/examples/bead.ngc _bead)
string(REPLACE "Y60\n" "G2 X420 Y60 I0 J60\n" _arc "${_bead}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/arc.ngc "${_arc}")
add_test(NAME test_gcode_cli_refuses_arc
  COMMAND ${PROJECT_SOURCE_DIR}/tests/host/refuses.sh 1 "arc.ngc:10: G2: arcs are not yet supported"
          ${CMAKE_CURRENT_BINARY_DIR}/cli-arc/out
          $<TARGET_FILE:rig-plan> ${CMAKE_CURRENT_BINARY_DIR}/arc.ngc
          --robot ${PROJECT_SOURCE_DIR}/examples/dispense_cell.toml
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/cli-arc/out)
set_tests_properties(test_gcode_cli_example test_gcode_cli_refuses_arc PROPERTIES LABELS gcode)

# The reader's fuzz target is tests/fuzz/fuzz_gcode.cpp (docs/fuzzing.md).
