# The device record (rig_device_record.h): written by rig-image on the host, read by the
# firmware at boot.
add_library(rig_device_record STATIC rig_device_record.c)
target_include_directories(rig_device_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_device_record PUBLIC rig_core rig_hal_sim rig_canopen)
rig_c_warnings(rig_device_record)
