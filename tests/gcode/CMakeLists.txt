# The G-code front end (issue 14): the reader's refusals, programs planned and read back, and
# rig-plan on the example program.
foreach(name refusals programs)
  rig_cmocka_test(test_gcode_${name} test_gcode_${name}.cpp LIBS rig_planner LABELS gcode)
  target_include_directories(test_gcode_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner)
  target_compile_definitions(test_gcode_${name} PRIVATE
    RIG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
  # As for rig_planner: Eigen at -O0 would put the suite over its time budget.
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_options(test_gcode_${name} PRIVATE -O1)
  endif()
endforeach()

# rig-plan PROGRAM --robot ROBOT: the example plans and writes its files (exit 0); a program
# with an arc is refused (exit 1) and its output directory is never created.
add_test(NAME test_gcode_cli_example
  COMMAND rig-plan ${PROJECT_SOURCE_DIR}/examples/bead.ngc
          --robot ${PROJECT_SOURCE_DIR}/examples/dispense_cell.toml
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/cli-bead)
file(READ ${PROJECT_SOURCE_DIR}/examples/bead.ngc _bead)
string(REPLACE "Y60\n" "G2 X420 Y60 I0 J60\n" _arc "${_bead}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/arc.ngc "${_arc}")
add_test(NAME test_gcode_cli_refuses_arc
  COMMAND rig-plan ${CMAKE_CURRENT_BINARY_DIR}/arc.ngc
          --robot ${PROJECT_SOURCE_DIR}/examples/dispense_cell.toml
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/cli-arc)
add_test(NAME test_gcode_cli_arc_wrote_nothing
  COMMAND ${CMAKE_COMMAND} -E cat ${CMAKE_CURRENT_BINARY_DIR}/cli-arc/report.txt)
set_tests_properties(test_gcode_cli_arc_wrote_nothing PROPERTIES DEPENDS test_gcode_cli_refuses_arc)
set_tests_properties(test_gcode_cli_refuses_arc PROPERTIES
  PASS_REGULAR_EXPRESSION "arc.ngc:10: G2: arcs are not yet supported")
set_tests_properties(test_gcode_cli_arc_wrote_nothing PROPERTIES WILL_FAIL TRUE)
set_tests_properties(test_gcode_cli_example test_gcode_cli_refuses_arc
  test_gcode_cli_arc_wrote_nothing PROPERTIES LABELS gcode)
