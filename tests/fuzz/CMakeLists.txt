# Fuzzing (docs/fuzzing.md). Each target is one libFuzzer entry point, fuzz_NAME.cpp, with its
# committed seed corpus in corpus/NAME/.
#
# The clang build (RIG_FUZZ, made by tools/build-fuzz.sh in its own folder) links each into a
# libFuzzer binary with ASan and UBSan. The main build runs that build as a test fixture
# (fuzz_build), then each target for 30 s (fuzz_NAME, label fuzz; no crash, leak, sanitizer
# report or input slower than 10 s), and replays every committed seed through the same entry
# point in its own build (fuzz_replay_NAME), so the crashes fixed stay fixed with any compiler.
set(RIG_FUZZ_TARGETS taught_data task_file gcode device_file can_master link)
set(_libs_taught_data rig_taught_data)
set(_libs_task_file rig_planner)
set(_libs_gcode rig_planner)
set(_libs_device_file rig_host_common)
set(_libs_can_master rig_can_drive rig_canopen m)
set(_libs_link rig_link rig_hal_sim m)

function(rig_fuzz_entry target name)
  target_link_libraries(${target} PRIVATE ${_libs_${name}})
  rig_cxx_warnings(${target})
  # As for rig_planner: Eigen at -O0 is too slow to fuzz or replay.
  if(CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_options(${target} PRIVATE -O1)
  endif()
endfunction()

if(RIG_FUZZ)
  set(_all)
  foreach(name ${RIG_FUZZ_TARGETS})
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    rig_fuzz_entry(fuzz_${name} ${name})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    list(APPEND _all fuzz_${name})
  endforeach()
  add_custom_target(fuzz_targets DEPENDS ${_all})
  return()
endif()

add_test(NAME fuzz_build COMMAND ${PROJECT_SOURCE_DIR}/tools/build-fuzz.sh ${CMAKE_BINARY_DIR}/fuzz)
set_tests_properties(fuzz_build PROPERTIES LABELS "fuzz;build" FIXTURES_SETUP fuzz_build
  TIMEOUT 1800)
foreach(name ${RIG_FUZZ_TARGETS})
  add_test(NAME fuzz_${name} COMMAND ${PROJECT_SOURCE_DIR}/tools/fuzz.sh ${CMAKE_BINARY_DIR}/fuzz ${name} 30)
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_build TIMEOUT 300)

  add_executable(fuzz_replay_${name} fuzz_${name}.cpp fuzz_replay.cpp)
  rig_fuzz_entry(fuzz_replay_${name} ${name})
  add_test(NAME fuzz_replay_${name}
    COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS "fuzz;unit")
endforeach()
