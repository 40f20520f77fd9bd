# The serial link (docs/serial-link.md): the frame codec and messages, shared by the device
# and the host client, and the device-side server. C11, no heap; host and Cortex-M alike.

add_library(rig_link STATIC
  rig_link_frame.c
  rig_link_messages.c
  rig_link_plan.c
  rig_link_server.c)
target_include_directories(rig_link PUBLIC .)
target_link_libraries(rig_link PUBLIC rig_taught_data rig_core)
rig_c_warnings(rig_link)
