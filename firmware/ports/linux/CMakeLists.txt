add_library(rig_port_linux STATIC rig_linux_loop.c)
target_include_directories(rig_port_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_port_linux PUBLIC rig_core)
rig_c_warnings(rig_port_linux)
