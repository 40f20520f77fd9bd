rig_cmocka_test(test_link_frame test_link_frame.c LIBS rig_link LABELS unit)
rig_cmocka_test(test_link_server test_link_server.c LIBS rig_link rig_hal_sim m LABELS unit)
