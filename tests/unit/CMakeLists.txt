rig_cmocka_test(test_taught_data test_taught_data.c LIBS rig_taught_data m LABELS unit)
rig_cmocka_test(test_compensator test_compensator.c LIBS rig_core rig_hal_sim m LABELS unit)
rig_cmocka_test(test_plant test_plant.c LIBS rig_hal_sim m LABELS unit)
rig_cmocka_test(test_runtime test_runtime.c LIBS rig_core rig_hal_sim m LABELS unit)
