# Comedi back-end tests (docs/dac.md). Label `unit`: the HAL over a stand-in comedilib table
# (counter set-up, unwrapping, ranges, errors, 0 V). Label `comedi`: the real Comedi stack,
# comedi.ko and comedi_test.ko, in the qemu VM of tools/vm (the host kernel has no Comedi):
# rig-play --hal comedi against a loopback plant, and every refusal and fault.
rig_cmocka_test(test_comedi_hal test_comedi_hal.c LIBS rig_hal_comedi m LABELS unit)

add_executable(loopback_plant loopback_plant.c)
target_link_libraries(loopback_plant PRIVATE rig_hal_comedi rig_hal_sim)
rig_c_warnings(loopback_plant)

add_executable(comedi_probe comedi_probe.c)
target_link_libraries(comedi_probe PRIVATE rig_hal_comedi)
rig_c_warnings(comedi_probe)

add_executable(bench_comedi_hal bench_comedi_hal.c)
target_link_libraries(bench_comedi_hal PRIVATE rig_hal_comedi)
rig_c_warnings(bench_comedi_hal)

# One VM boot for every scenario. Both trees are shared (writable): outside its shares the VM
# sees the host's root read-only with an empty /tmp, and a build may well live under /tmp.
add_test(NAME comedi_vm_integration
  COMMAND ${PROJECT_SOURCE_DIR}/tools/vm/run.sh --timeout 1500 --share ${PROJECT_SOURCE_DIR}
          --share ${CMAKE_BINARY_DIR}
          -- python3 ${CMAKE_CURRENT_SOURCE_DIR}/comedi_test.py --build ${CMAKE_BINARY_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# One VM at a time, as the vcan test (tests/can/CMakeLists.txt).
set_tests_properties(comedi_vm_integration PROPERTIES LABELS comedi TIMEOUT 1600
  RESOURCE_LOCK rig_vm)

# The [comedi] table of device files and its refusals, through rig-play (no card needed).
add_test(NAME test_comedi_device_file
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_comedi_device_file.sh ${CMAKE_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(test_comedi_device_file PROPERTIES LABELS "unit")
