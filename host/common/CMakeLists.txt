# What every host tool shares: reading device files and taught-data files with messages that
# say what and where.
# The rules every tool's files are read and written by: input and output checks, the top-level
# catch, and the TOML rules shared by task, robot and device files.
add_library(rig_host_files STATIC file_checks.cpp toml_rules.cpp)
target_include_directories(rig_host_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_host_files PUBLIC PkgConfig::TOMLPLUSPLUS)
rig_cxx_warnings(rig_host_files)

add_library(rig_host_taught_data STATIC taught_data_file.cpp)
target_include_directories(rig_host_taught_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_host_taught_data PUBLIC rig_taught_data rig_host_files)
rig_cxx_warnings(rig_host_taught_data)

add_library(rig_host_common STATIC device_file.cpp plan_player.cpp sample_problem.cpp)
target_include_directories(rig_host_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_host_common PUBLIC rig_host_taught_data rig_core rig_hal_sim
                      rig_canopen PkgConfig::TOMLPLUSPLUS)
rig_cxx_warnings(rig_host_common)
