# The planner library and the rig-plan tool. Stages, one file each:
# task_file/task_check (input) -> path, corner (geometry) -> time_law, line_profile,
# arc_speed (time law) -> sampling -> measure -> output.
add_library(rig_planner STATIC
  task.cpp
  task_file.cpp
  task_check.cpp
  gcode_lexer.cpp
  gcode_task.cpp
  workspace_check.cpp
  kinematics.cpp
  corner.cpp
  corner_g2.cpp
  path.cpp
  arc_speed.cpp
  line_profile.cpp
  time_law.cpp
  time_law_optimal.cpp
  s_curve.cpp
  time_law_jerk.cpp
  sampling.cpp
  event_samples.cpp
  measure.cpp
  stop_reserve.cpp
  plan_samples.cpp
  servo_model.cpp
  plan_paper.cpp
  plan_conventional.cpp
  taught_data_file.cpp
  csv_file.cpp
  report.cpp
  output.cpp)
target_include_directories(rig_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_planner PUBLIC Eigen3::Eigen PkgConfig::TOMLPLUSPLUS rig_host_taught_data rig_core)
rig_cxx_warnings(rig_planner)

add_executable(rig-plan rig_plan.cpp)
target_link_libraries(rig-plan PRIVATE rig_planner)
rig_cxx_warnings(rig-plan)

# Eigen at -O0 is some 20x slower than at -O1 (every coefficient access is a call), which
# would put the planner's tests over their time budget in the Debug + sanitizer build. -O1 is
# also what the AddressSanitizer documentation recommends; debugging info is kept.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  target_compile_options(rig_planner PRIVATE -O1)
endif()
