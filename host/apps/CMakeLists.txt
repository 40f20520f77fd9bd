# Command-line tools. CLI11 is header-only (Debian libcli11-dev).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

function(rig_tool name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${CLI11_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE rig_host_common ${ARGN})
  rig_cxx_warnings(${name})
endfunction()

rig_tool(rig-td rig_td.cpp)
rig_tool(rig-fixture rig_fixture.cpp)
rig_tool(rig-play rig_play.cpp rig_port_linux rig_hal_socketcan rig_hal_comedi)
rig_tool(rig-image rig_image.cpp rig_device_record)
target_include_directories(rig-image PRIVATE ${PROJECT_SOURCE_DIR}/firmware/ports/stm32f4)
rig_tool(rig-link rig_link.cpp rig_link)
