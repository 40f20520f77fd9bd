rig_cmocka_test(test_link_frame test_link_frame.c LIBS rig_link LABELS unit)
