# One set of warnings for every target, host and Cortex-M alike; any warning fails the build.
set(RIG_C_WARNINGS -Wall -Wextra -Werror -Wconversion -Wshadow -Wstrict-prototypes
    -Wmissing-prototypes -Wdouble-promotion -Wundef)
set(RIG_CXX_WARNINGS -Wall -Wextra -Werror -Wshadow)

function(rig_c_warnings target)
  target_compile_options(${target} PRIVATE ${RIG_C_WARNINGS})
endfunction()

function(rig_cxx_warnings target)
  target_compile_options(${target} PRIVATE ${RIG_CXX_WARNINGS})
endfunction()
