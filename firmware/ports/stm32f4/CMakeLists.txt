# The STM32F405/407 image of the reference input generator (docs/firmware.md): start-up,
# clock, tick, serial and watchdog of this part, around the portable runtime. Another part is
# another folder beside this one (firmware/ports/<part>/).
add_executable(rig_generator_stm32f405
  stm32f4_startup.c
  stm32f4_clock.c
  stm32f4_tick.c
  stm32f4_usart.c
  stm32f4_console.c
  stm32f4_watchdog.c
  semihosting.c
  stm32f4_generator.c)
target_include_directories(rig_generator_stm32f405 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_generator_stm32f405 PRIVATE
  rig_device_record rig_link rig_stm32f4_drivers rig_core rig_taught_data rig_hal_sim m)
rig_c_warnings(rig_generator_stm32f405)
set(RIG_STM32_LD ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
target_link_options(rig_generator_stm32f405 PRIVATE
  -T${RIG_STM32_LD} -nostartfiles -Wl,--gc-sections
  -Wl,-Map=$<TARGET_FILE_DIR:rig_generator_stm32f405>/rig_generator_stm32f405.map
  -Wl,--print-memory-usage)
set_target_properties(rig_generator_stm32f405 PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${RIG_STM32_LD})
add_custom_command(TARGET rig_generator_stm32f405 POST_BUILD
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:rig_generator_stm32f405>
          $<TARGET_FILE_DIR:rig_generator_stm32f405>/rig_generator_stm32f405.bin
  COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:rig_generator_stm32f405>
          $<TARGET_FILE_DIR:rig_generator_stm32f405>/rig_generator_stm32f405.hex
  VERBATIM)
