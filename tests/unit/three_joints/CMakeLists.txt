# test_taught_data on the taught-data code built with RIG_JOINTS = 3 instead of the host's 8:
# the format keeps its 8 slots, and a plan of more joints than the build holds is refused.
get_directory_property(_defs COMPILE_DEFINITIONS)
list(FILTER _defs EXCLUDE REGEX "^RIG_MAX_JOINTS=")
set_directory_properties(PROPERTIES COMPILE_DEFINITIONS "${_defs};RIG_MAX_JOINTS=3")
set(_td ${PROJECT_SOURCE_DIR}/firmware/taught_data)
rig_cmocka_test(test_taught_data_3_joints ${CMAKE_CURRENT_SOURCE_DIR}/../test_taught_data.c
                ${_td}/rig_crc32.c ${_td}/rig_td_layout.c ${_td}/rig_td_reader.c ${_td}/rig_td_writer.c
                LIBS m LABELS unit)
target_include_directories(test_taught_data_3_joints PRIVATE ${_td} ${PROJECT_SOURCE_DIR}/hal)
