rig_cmocka_test(test_taught_data test_taught_data.c LIBS rig_taught_data m LABELS unit)
# The same tests on the taught-data code built for 3 joints (a folder of its own: the build
# option is a definition of the whole directory).
add_subdirectory(three_joints)
rig_cmocka_test(test_compensator test_compensator.c LIBS rig_core rig_hal_sim m LABELS unit)
rig_cmocka_test(test_divide test_divide.c LIBS rig_core LABELS unit)
rig_cmocka_test(test_plant test_plant.c LIBS rig_hal_sim m LABELS unit)
rig_cmocka_test(test_runtime test_runtime.c LIBS rig_core rig_hal_sim m LABELS unit)
rig_cmocka_test(test_device_record test_device_record.c LIBS rig_device_record m LABELS unit)
