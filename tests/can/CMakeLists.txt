# CAN back-end tests. Label `unit`: the protocol logic, I/O-free. Label `vcan`: separate
# processes on a vcan interface (tools/vm/run.sh provides one where the host has none).
rig_cmocka_test(test_can_protocol test_can_protocol.c LIBS rig_canopen LABELS unit)
add_library(can_bus_fixture STATIC can_bus_fixture.c)
target_include_directories(can_bus_fixture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMOCKA_INCLUDE_DIR})
target_link_libraries(can_bus_fixture PUBLIC rig_can_drive rig_canopen)
rig_c_warnings(can_bus_fixture)
rig_cmocka_test(test_can_master test_can_master.c
  ${PROJECT_SOURCE_DIR}/hal/socketcan/rig_can_describe.c LIBS can_bus_fixture m LABELS unit)
rig_cmocka_test(test_can_loop test_can_loop.c LIBS can_bus_fixture rig_core rig_hal_sim m LABELS unit)

# The master side of the vcan integration tests (a fixture plan through the runtime on the
# SocketCAN HAL; stands in for rig_play --hal socketcan).
add_executable(can_play can_play.c)
target_link_libraries(can_play PRIVATE rig_hal_socketcan rig_core rig_hal_sim m)
rig_c_warnings(can_play)

# The vcan integration tests: separate processes on vcan0, inside tools/vm/run.sh (which runs
# them directly where the host has vcan, in a qemu VM otherwise). They need tools/vm/setup.sh
# (qemu, can-utils, python-can, canopen) and the targets below.
# python3 from PATH at test time: the one tools/vm/setup.sh installed python-can and canopen for.
# Both trees are shared: outside its shares the VM sees the host's root with an empty /tmp,
# and a clone may well live under /tmp.
add_test(NAME can_vcan_integration
  COMMAND ${PROJECT_SOURCE_DIR}/tools/vm/run.sh --timeout 1500 --share ${PROJECT_SOURCE_DIR}
          --share ${CMAKE_BINARY_DIR}
          -- python3 ${CMAKE_CURRENT_SOURCE_DIR}/vcan_test.py --build ${CMAKE_BINARY_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# One VM at a time (RESOURCE_LOCK): the comedi test boots the same image, which a fresh
# machine builds on first use, and two TCG guests on 2 cores only slow each other.
set_tests_properties(can_vcan_integration PROPERTIES LABELS vcan TIMEOUT 1600
  RESOURCE_LOCK rig_vm)

# The HAL adapter over a fake socket layer (fake_socketcan.c stands in for rig_socketcan.c).
rig_cmocka_test(test_can_hal test_can_hal.c fake_socketcan.c
  ${PROJECT_SOURCE_DIR}/hal/socketcan/rig_can_hal.c
  ${PROJECT_SOURCE_DIR}/hal/socketcan/rig_can_hal_stop.c LIBS rig_canopen m LABELS unit)
