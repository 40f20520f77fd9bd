# The closed loop on the host: the firmware's runtime core with the simulated HAL, and the
# measures of the realized motion (issue 4).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_library(rig_simulation STATIC closed_loop.cpp motion_metrics.cpp simulation_report.cpp)
target_include_directories(rig_simulation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_simulation PUBLIC rig_host_common rig_planner)
rig_cxx_warnings(rig_simulation)

add_executable(rig-simulate rig_simulate.cpp)
target_include_directories(rig-simulate PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(rig-simulate PRIVATE rig_simulation)
rig_cxx_warnings(rig-simulate)
