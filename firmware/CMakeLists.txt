# The runtime of the reference input generator. C11, no heap, no recursion; builds for the
# host and for Cortex-M alike.

add_library(rig_taught_data STATIC
  taught_data/rig_crc32.c
  taught_data/rig_td_layout.c
  taught_data/rig_td_reader.c
  taught_data/rig_td_writer.c)
target_include_directories(rig_taught_data PUBLIC taught_data)
target_link_libraries(rig_taught_data PUBLIC rig_hal)
rig_c_warnings(rig_taught_data)

add_library(rig_core STATIC
  core/rig_compensator.c
  core/rig_telemetry.c
  core/rig_device_config.c
  core/rig_runtime.c
  core/rig_events.c
  core/rig_supervisor.c
  core/rig_playback.c
  core/rig_sample_check.c
  core/rig_plan_check.c
  core/rig_names.c
  core/rig_divide.c)
target_include_directories(rig_core PUBLIC core)
target_link_libraries(rig_core PUBLIC rig_taught_data rig_hal)
rig_c_warnings(rig_core)
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(rig_core PUBLIC m)
else()
  # A generator reports a bad field by name; the sentences of what it must be are the host's
  # (rig_device_config.c).
  target_compile_definitions(rig_core PRIVATE RIG_CONFIG_TEXT=0)
endif()

add_subdirectory(link)
add_subdirectory(ports/stm32f4/drivers) # host and Cortex-M: tests/stm32 runs them on models
add_subdirectory(device_record)

if(RIG_HOST_BUILD)
  add_subdirectory(ports/linux)
else()
  add_subdirectory(ports/stm32f4)
endif()
