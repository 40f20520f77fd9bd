# The STM32F405 drivers against register models (QEMU models neither the DAC nor bxCAN, nor
# encoder counting, nor flash programming): docs/stm32-drivers.md.
add_library(stm32_register_models STATIC bxcan_model.c dac_model.c tim_model.c flash_model.c)
target_include_directories(stm32_register_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(stm32_register_models PUBLIC rig_stm32f4_drivers)
rig_c_warnings(stm32_register_models)

rig_cmocka_test(test_stm32_servo test_stm32_servo.c
  LIBS rig_stm32f4_drivers stm32_register_models LABELS unit)
rig_cmocka_test(test_stm32_bxcan test_stm32_bxcan.c
  LIBS rig_stm32f4_drivers stm32_register_models LABELS unit)

rig_cmocka_test(test_stm32_flash test_stm32_flash.c
  LIBS rig_stm32f4_drivers stm32_register_models LABELS unit)

# The CANopen master's HAL adapter over bxCAN as the image links it (rig_stm32f4_can_hal), on
# the model, with simulated drives.
rig_cmocka_test(test_stm32_can_hal test_stm32_can_hal.c
  LIBS rig_stm32f4_can_hal stm32_register_models rig_can_drive m LABELS unit)
