find_library(CMOCKA_LIBRARY cmocka REQUIRED)
find_path(CMOCKA_INCLUDE_DIR cmocka.h REQUIRED)

# rig_cmocka_test(name source... LIBS lib... LABELS label...)
function(rig_cmocka_test name)
  cmake_parse_arguments(ARG "" "" "LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} ${CMOCKA_LIBRARY})
  get_target_property(_srcs ${name} SOURCES)
  list(GET _srcs 0 _first)
  if(_first MATCHES "\\.c$")
    rig_c_warnings(${name})
  else()
    rig_cxx_warnings(${name})
  endif()
  add_test(NAME ${name} COMMAND ${name})
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# The Cortex-M build is part of the suite: the same sources must build for the device with the
# same warnings, into the image the QEMU tests boot. No toolchain is a failure, not a skip
# (tools/setup-deps.sh installs it).
find_program(ARM_GCC arm-none-eabi-gcc)
if(NOT ARM_GCC)
  message(FATAL_ERROR "arm-none-eabi-gcc not found: the suite's cortex_m_build test and the "
    "QEMU tests need it (Debian gcc-arm-none-eabi, libnewlib-arm-none-eabi; tools/setup-deps.sh "
    "installs them)")
endif()
add_test(NAME cortex_m_build
         COMMAND ${PROJECT_SOURCE_DIR}/tools/build-cortex-m.sh ${CMAKE_BINARY_DIR}/cortex-m)
set_tests_properties(cortex_m_build PROPERTIES LABELS "build" FIXTURES_SETUP cortex_m_image)

add_subdirectory(unit)
add_subdirectory(firmware)
add_subdirectory(sim)
add_subdirectory(host)
add_subdirectory(planner)
add_subdirectory(can)
add_subdirectory(comedi)
add_subdirectory(link)
add_subdirectory(stm32)
add_subdirectory(gcode)
add_subdirectory(install)
add_subdirectory(fresh)
add_subdirectory(fuzz)
add_subdirectory(bad_inputs)
