# The HAL interface (one header) and its back-ends, one folder each.
add_library(rig_hal INTERFACE)
target_include_directories(rig_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_library(rig_hal_sim STATIC sim/rig_plant.c sim/rig_sim_hal.c)
target_include_directories(rig_hal_sim PUBLIC sim)
target_link_libraries(rig_hal_sim PUBLIC rig_hal)
rig_c_warnings(rig_hal_sim)
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(rig_hal_sim PUBLIC m)
endif()
# The CANopen protocol logic builds for the Cortex-M too; its socket layer only on Linux.
add_subdirectory(socketcan)
# The Comedi DAQ back-end (docs/dac.md): Linux hosts only.
if(RIG_HOST_BUILD AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_subdirectory(comedi)
endif()
