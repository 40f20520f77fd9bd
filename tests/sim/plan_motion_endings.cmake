# Plans the two tasks test_motion_endings plays: the paper's (examples/paper_task.toml) and
# the same path at 1 m/s. Usage: cmake -DRIG_PLAN=... -DSOURCE=... -DOUT=... -P this file
file(READ ${SOURCE}/examples/paper_task.toml task)
string(REPLACE "assigned_velocity = 0.4 " "assigned_velocity = 1.0 " fast "${task}")
if(fast STREQUAL task)
  message(FATAL_ERROR "examples/paper_task.toml: no 'assigned_velocity = 0.4' line to change")
endif()
file(MAKE_DIRECTORY ${OUT})
file(WRITE ${OUT}/fast_task.toml "${fast}")
foreach(pair "paper;${SOURCE}/examples/paper_task.toml" "fast;${OUT}/fast_task.toml")
  list(GET pair 0 name)
  list(GET pair 1 path)
  execute_process(COMMAND ${RIG_PLAN} ${path} --out-dir ${OUT}/${name} RESULT_VARIABLE status
                  OUTPUT_QUIET)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "rig-plan ${path}: exit ${status}")
  endif()
endforeach()
