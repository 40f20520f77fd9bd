# The STM32F405 image under QEMU's netduinoplus2 (qemu_generator_test.py): it needs the image,
# which the cortex_m_build test builds (fixture cortex_m_image), and the host tools.
find_program(QEMU_SYSTEM_ARM qemu-system-arm REQUIRED) # tools/setup-deps.sh installs it
add_test(NAME qemu_generator
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/qemu_generator_test.py --build ${CMAKE_BINARY_DIR}
          --image ${CMAKE_BINARY_DIR}/cortex-m/firmware/ports/stm32f4/rig_generator_stm32f405.elf)
set_tests_properties(qemu_generator PROPERTIES LABELS "firmware" TIMEOUT 600
  FIXTURES_REQUIRED cortex_m_image)
# The CANopen image: boots, checks record and plan, finds no bxCAN under QEMU, never arms.
add_test(NAME qemu_generator_can
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/qemu_generator_test.py --build ${CMAKE_BINARY_DIR}
          --image ${CMAKE_BINARY_DIR}/cortex-m/firmware/ports/stm32f4/rig_generator_stm32f405.elf
          --can-image ${CMAKE_BINARY_DIR}/cortex-m/firmware/ports/stm32f4/rig_generator_stm32f405_can.elf
          --only can)
set_tests_properties(qemu_generator_can PROPERTIES LABELS "firmware" TIMEOUT 300
  FIXTURES_REQUIRED cortex_m_image)

# No software double in the tick a board runs (issue 10, item 5): tools/firmware_budget.py walks
# the images' call graphs from the tick interrupt (the CANopen image's whole; the simulated
# servo's with the register-level DAC/encoder back-end in the HAL's place), and fails on any
# libgcc double routine (__aeabi_d*, __aeabi_[fi]2d, __aeabi_d2*, and their GCC names) it
# reaches (docs/firmware.md, "Numbers on the M4F").
add_test(NAME firmware_no_soft_double
  COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/firmware_budget.py ${CMAKE_BINARY_DIR}/cortex-m
          --no-soft-double)
set_tests_properties(firmware_no_soft_double PROPERTIES LABELS "firmware"
  FIXTURES_REQUIRED cortex_m_image)
