# The Comedi back-end (docs/dac.md): analogue velocity commands and encoder or analogue
# feedback through a DAQ card driven by Comedi, with comedilib (Debian libcomedi-dev,
# installed by tools/setup-deps.sh). Linux only.
#
# rig_comedi_encoder: unwrapping and scaling of counter readings (no I/O).
# rig_hal_comedi:     the rig_hal adapter over a table of comedilib calls (rig_comedi_lib),
#                     and the lockstep test mode (POSIX semaphores).
find_path(COMEDILIB_INCLUDE_DIR comedilib.h REQUIRED)
find_library(COMEDILIB_LIBRARY comedi REQUIRED)

add_library(rig_comedi_encoder STATIC rig_comedi_encoder.c)
target_include_directories(rig_comedi_encoder PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rig_comedi_encoder PUBLIC m)
rig_c_warnings(rig_comedi_encoder)

add_library(rig_hal_comedi STATIC rig_comedi_hal.c rig_comedi_lib.c rig_comedi_lockstep.c)
target_include_directories(rig_hal_comedi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${COMEDILIB_INCLUDE_DIR})
target_link_libraries(rig_hal_comedi PUBLIC rig_hal rig_comedi_encoder ${COMEDILIB_LIBRARY} m)
rig_c_warnings(rig_hal_comedi)
