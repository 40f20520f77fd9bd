# The STM32F405/407 images of the reference input generator (docs/firmware.md): start-up,
# clock, tick, serial and watchdog of this part, around the portable runtime. Another part is
# another folder beside this one (firmware/ports/<part>/).
#
# One image per HAL back-end, from the same generator: the table below names, for each, its
# back-end file (stm32f4_backend.h) and the libraries that file needs. Another back-end is one
# more line.
#   image suffix | back-end file            | libraries
set(RIG_STM32F4_IMAGES
  "|stm32f4_backend_sim.c|rig_hal_sim"
  "_can|stm32f4_backend_can.c|rig_stm32f4_can_hal")

set(RIG_STM32_LD ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)
foreach(row IN LISTS RIG_STM32F4_IMAGES)
  string(REPLACE "|" ";" fields "${row}")
  list(GET fields 0 suffix)
  list(GET fields 1 backend)
  list(GET fields 2 backend_libraries)
  set(image rig_generator_stm32f405${suffix})
  add_executable(${image}
    stm32f4_startup.c
    stm32f4_clock.c
    stm32f4_tick.c
    stm32f4_usart.c
    stm32f4_console.c
    stm32f4_watchdog.c
    semihosting.c
    stm32f4_generator.c
    ${backend})
  target_include_directories(${image} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${image} PRIVATE
    rig_device_record rig_link rig_stm32f4_drivers rig_core rig_taught_data ${backend_libraries} m)
  rig_c_warnings(${image})
  target_link_options(${image} PRIVATE
    -T${RIG_STM32_LD} -nostartfiles -Wl,--gc-sections
    -Wl,-Map=$<TARGET_FILE_DIR:${image}>/${image}.map
    -Wl,--print-memory-usage)
  set_target_properties(${image} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${RIG_STM32_LD})
  add_custom_command(TARGET ${image} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${image}>
            $<TARGET_FILE_DIR:${image}>/${image}.bin
    COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${image}>
            $<TARGET_FILE_DIR:${image}>/${image}.hex
    VERBATIM)
endforeach()
