# The bad-input catalogue (catalogue.toml, run_catalogue.py): every case one tool on one bad
# input, its exact exit status and message, nothing written or overwritten; and the check
# that docs/bad-inputs.md is what the catalogue gives.
add_test(NAME bad_inputs
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_catalogue.py --source ${PROJECT_SOURCE_DIR}
                 --tool rig-plan=$<TARGET_FILE:rig-plan>
                 --tool rig-simulate=$<TARGET_FILE:rig-simulate>
                 --tool rig-play=$<TARGET_FILE:rig-play>
                 --tool rig-td=$<TARGET_FILE:rig-td>
                 --tool rig-image=$<TARGET_FILE:rig-image>
                 --tool rig-fixture=$<TARGET_FILE:rig-fixture>
                 --tool rig-drive-sim=$<TARGET_FILE:rig-drive-sim>
                 --tool rig-link=$<TARGET_FILE:rig-link>)
set_tests_properties(bad_inputs PROPERTIES LABELS "bad-input")

add_test(NAME bad_inputs_doc
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_catalogue.py --source ${PROJECT_SOURCE_DIR}
                 --check-doc ${PROJECT_SOURCE_DIR}/docs/bad-inputs.md)
set_tests_properties(bad_inputs_doc PROPERTIES LABELS "bad-input")
