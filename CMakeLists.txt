cmake_minimum_required(VERSION 3.20)
project(rig VERSION 0.1.0 LANGUAGES C CXX)

# The Cortex-M build (toolchain file cmake/arm-none-eabi.cmake) builds only the runtime core
# and the simulated HAL as static libraries: everything else is a host tool.
if(CMAKE_CROSSCOMPILING)
  set(RIG_HOST_BUILD OFF)
else()
  set(RIG_HOST_BUILD ON)
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/warnings.cmake)

# The Cortex-M build records each function's stack use and calls (tools/firmware_budget.py).
if(CMAKE_CROSSCOMPILING)
  add_compile_options(-fcallgraph-info=su)
endif()

# Build options that size the runtime's tables (docs/firmware.md, "Numbers on the M4F"): the
# most joints the build holds (hal/rig_joints.h; the taught-data format keeps its 8 slots
# whatever this is), the sample FIFO and the telemetry ring (powers of two). The host holds
# every plan the format can carry; the image what an F405 cell drives, in little RAM: its main
# loop wakes at every tick and drains the telemetry ring into the link's USART ring (which
# holds 4 more), so 4 records bridge 3 ticks of a late main loop; a link slower than the
# records (6 joints at 1 kHz need more than 2 Mbaud) drops them, counted, however large the
# ring.
if(CMAKE_CROSSCOMPILING)
  set(RIG_JOINTS 6 CACHE STRING "most joints the build holds (1-8)")
  set(RIG_SAMPLE_FIFO 512 CACHE STRING "samples the FIFO queues (a power of two)")
  set(RIG_TELEMETRY_RECORDS 4 CACHE STRING "telemetry records the ring holds (a power of two)")
else()
  set(RIG_JOINTS 8 CACHE STRING "most joints the build holds (1-8)")
  set(RIG_SAMPLE_FIFO 2048 CACHE STRING "samples the FIFO queues (a power of two)")
  set(RIG_TELEMETRY_RECORDS 256 CACHE STRING "telemetry records the ring holds (a power of two)")
endif()
add_compile_definitions(RIG_MAX_JOINTS=${RIG_JOINTS} RIG_SAMPLE_FIFO_CAPACITY=${RIG_SAMPLE_FIFO}u
                        RIG_TELEMETRY_CAPACITY=${RIG_TELEMETRY_RECORDS}u)

# No fused multiply-add: the Cortex-M4F has VFMA, x86-64 builds have none by default, and
# clang contracts a * b + c by default (GCC does not in ISO C), so the tick must round each
# operation on its own to be tick for tick identical on both (docs/firmware.md).
add_compile_options(-ffp-contract=off)

option(RIG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The fuzz build (tools/build-fuzz.sh, docs/fuzzing.md): clang, every library instrumented for
# libFuzzer with ASan and UBSan; only the fuzz targets are built there.
option(RIG_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(RIG_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RIG_FUZZ needs clang (tools/build-fuzz.sh)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer
                      -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/tests/fuzz/coverage_ignore.txt)
  add_link_options(-fsanitize=address,undefined)
elseif(RIG_SANITIZE AND RIG_HOST_BUILD)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(firmware)
add_subdirectory(hal)

if(RIG_HOST_BUILD)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)
  add_subdirectory(host)
  # Every program a user runs: `cmake --build BUILD --target rig-tools` (tools/demo.sh).
  set(RIG_PROGRAMS rig-plan rig-simulate rig-play rig-td rig-fixture rig-image rig-link)
  if(TARGET rig-drive-sim)
    list(APPEND RIG_PROGRAMS rig-drive-sim)
  endif()
  add_custom_target(rig-tools)
  add_dependencies(rig-tools ${RIG_PROGRAMS})
  include(cmake/install.cmake)
  if(RIG_FUZZ)
    add_subdirectory(tests/fuzz)
  else()
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()
