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

option(RIG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(RIG_SANITIZE AND RIG_HOST_BUILD)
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
  enable_testing()
  add_subdirectory(tests)
endif()
