# The STM32F405 image under QEMU's netduinoplus2 (qemu_generator_test.py): it needs the image,
# which the cortex_m_build test builds (fixture cortex_m_image), and the host tools.
find_program(QEMU_SYSTEM_ARM qemu-system-arm REQUIRED) # tools/setup-deps.sh installs it
add_test(NAME qemu_generator
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/qemu_generator_test.py --build ${CMAKE_BINARY_DIR}
          --image ${CMAKE_BINARY_DIR}/cortex-m/firmware/ports/stm32f4/rig_generator_stm32f405.elf)
set_tests_properties(qemu_generator PROPERTIES LABELS "firmware" TIMEOUT 600
  FIXTURES_REQUIRED cortex_m_image)
