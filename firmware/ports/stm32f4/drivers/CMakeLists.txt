# The STM32F405's peripheral drivers, register level (docs/stm32-drivers.md): the DAC and the
# encoder timers behind a velocity-mode rig_hal back-end, and bxCAN for the CANopen master.
# Plain C11 on a pointer to each register block: built for the Cortex-M image and for the host,
# where tests/stm32 runs them against register models.

add_library(rig_stm32f4_drivers STATIC
  stm32f4_dac.c
  stm32f4_encoder.c
  stm32f4_servo_hal.c
  stm32f4_bxcan.c
  stm32f4_flash.c)
target_include_directories(rig_stm32f4_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# rig_canopen for rig_can_frame.h only: the driver speaks the master's frame type.
target_link_libraries(rig_stm32f4_drivers PUBLIC rig_hal rig_canopen)
rig_c_warnings(rig_stm32f4_drivers)

# The CANopen master's HAL adapter on bxCAN: rig_can_hal.c with rig_socketcan.h's functions
# defined on the driver (stm32f4_can_socketcan.c) instead of on a Linux socket. A library of
# its own, so that nothing links it beside the socket layer by accident.
add_library(rig_stm32f4_can_hal STATIC
  stm32f4_can_socketcan.c
  ${PROJECT_SOURCE_DIR}/hal/socketcan/rig_can_hal.c)
target_link_libraries(rig_stm32f4_can_hal PUBLIC rig_stm32f4_drivers rig_canopen)
rig_c_warnings(rig_stm32f4_can_hal)
