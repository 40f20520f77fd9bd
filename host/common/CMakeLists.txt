# What every host tool shares: reading device files and taught-data files with messages that
# say what and where.
add_library(rig_host_taught_data STATIC taught_data_file.cpp)
target_include_directories(rig_host_taught_data PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_host_taught_data PUBLIC rig_taught_data)
rig_cxx_warnings(rig_host_taught_data)

add_library(rig_host_common STATIC device_file.cpp plan_player.cpp sample_problem.cpp)
target_include_directories(rig_host_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_host_common PUBLIC rig_host_taught_data rig_core rig_hal_sim
                      PkgConfig::TOMLPLUSPLUS)
rig_cxx_warnings(rig_host_common)
