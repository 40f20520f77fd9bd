# A project of someone else's that uses the installed rig: find_package(rig), then the C
# libraries as imported targets (tests/install/test_install.sh builds it against a DESTDIR).
cmake_minimum_required(VERSION 3.20)
project(rig_consumer LANGUAGES C)
find_package(rig 0.1 REQUIRED)
add_executable(rig_consumer rig_consumer.c)
target_link_libraries(rig_consumer PRIVATE rig::rig_taught_data rig::rig_core)
