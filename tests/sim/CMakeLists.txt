rig_cmocka_test(test_closed_loop test_closed_loop.c LIBS rig_core rig_hal_sim m LABELS sim)
