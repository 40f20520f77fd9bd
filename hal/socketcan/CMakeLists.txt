# The CANopen CiA 402 back-end (docs/can-bus.md).
#
# rig_canopen:   the master's protocol logic (CiA 301 framing, CiA 402 state machine, the
#                master). No I/O, plain C11: built for the Cortex-M too.
# rig_can_drive: the simulated drive's protocol logic around rig_plant. No I/O either.
# rig_hal_socketcan (Linux only): the SocketCAN layer, the rig_hal adapter and its fatal path.
# rig-drive-sim (Linux only): the drive simulator program.

add_library(rig_canopen STATIC rig_canopen.c rig_cia402.c rig_can_master.c)
target_include_directories(rig_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_canopen PUBLIC rig_hal)
rig_c_warnings(rig_canopen)

add_library(rig_can_drive STATIC rig_can_drive.c)
target_link_libraries(rig_can_drive PUBLIC rig_canopen rig_hal_sim)
rig_c_warnings(rig_can_drive)

if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(rig_canopen PUBLIC m)
endif()

if(RIG_HOST_BUILD AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_library(rig_hal_socketcan STATIC rig_socketcan.c rig_can_hal.c rig_can_hal_stop.c
              rig_can_describe.c)
  target_link_libraries(rig_hal_socketcan PUBLIC rig_canopen)
  rig_c_warnings(rig_hal_socketcan)

  # The run in C (rig_drive_sim.c), the command line in C++ with CLI11 as every rig tool.
  add_library(rig_drive_sim_run STATIC drive_sim/rig_drive_sim.c)
  target_include_directories(rig_drive_sim_run PUBLIC drive_sim)
  target_link_libraries(rig_drive_sim_run PUBLIC rig_can_drive rig_hal_socketcan)
  rig_c_warnings(rig_drive_sim_run)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_executable(rig-drive-sim drive_sim/rig_drive_sim_main.cpp)
  # cli_checks.hpp: the command-line checks every host tool shares.
  target_include_directories(rig-drive-sim PRIVATE ${CLI11_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/host/common)
  target_link_libraries(rig-drive-sim PRIVATE rig_drive_sim_run)
  rig_cxx_warnings(rig-drive-sim)
endif()
