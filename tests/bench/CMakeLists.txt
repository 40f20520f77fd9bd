# Planner benchmark (issue 3): prints figures, not a test.
add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE rig_planner)
rig_cxx_warnings(bench_planner)
