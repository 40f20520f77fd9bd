# Planner benchmark (issue 3): prints figures, not a test.
add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE rig_planner)
rig_cxx_warnings(bench_planner)

# Runtime tick benchmark: prints ns per tick for each compensator; not a test.
add_executable(bench_tick bench_tick.c)
target_link_libraries(bench_tick PRIVATE rig_core rig_hal_sim m)
rig_c_warnings(bench_tick)

# Time-law benchmark (issue 12): each law against the optimum on the same path; with
# tests/bench/time_law_table.py (stock python toppra beside it) the table of docs/planner.md.
add_executable(bench_time_laws bench_time_laws.cpp)
target_link_libraries(bench_time_laws PRIVATE rig_planner)
target_compile_definitions(bench_time_laws PRIVATE RIG_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
target_include_directories(bench_time_laws PRIVATE ${PROJECT_SOURCE_DIR}/tests/planner) # random_task.hpp
rig_cxx_warnings(bench_time_laws)
