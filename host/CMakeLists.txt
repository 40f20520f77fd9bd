# Host tools (C++17 + Eigen): they run on a PC, never on the device, and reach the taught-data
# format, the runtime and the simulated plant through the firmware's own C code.
add_subdirectory(common)
add_subdirectory(planner)
add_subdirectory(apps)
add_subdirectory(simulation)
