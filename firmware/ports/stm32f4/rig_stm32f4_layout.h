#ifndef RIG_STM32F4_LAYOUT_H
#define RIG_STM32F4_LAYOUT_H

/* The STM32F405/407 flash map of the reference input generator (1 MB part). Each partition is
 * a whole number of erase sectors (RM0090 section 3.3, table 5: sectors 0-3 of 16 KB, 4 of
 * 64 KB, 5-11 of 128 KB), so the firmware, the device record and the plan are flashed and
 * erased independently. Read by the linker script (through its own copy of the firmware
 * numbers), the image and the host tool rig-image, which writes the partitions. */

#define RIG_FLASH_BASE 0x08000000u

/* Sectors 0-4: the firmware (vector table first). */
#define RIG_FIRMWARE_ADDRESS 0x08000000u
#define RIG_FIRMWARE_SIZE 0x00020000u /* 128 KB */

/* Sector 5: the device record (rig_device_record.h): gains, limits, HAL set-up. */
#define RIG_DEVICE_RECORD_ADDRESS 0x08020000u
#define RIG_DEVICE_RECORD_SIZE 0x00020000u /* 128 KB, of which a record uses about 1 KB */
#define RIG_DEVICE_RECORD_FIRST_SECTOR 5u

/* Sectors 6-11: the plan, a taught-data file byte for byte (docs/taught-data-format.md). */
#define RIG_PLAN_ADDRESS 0x08040000u
#define RIG_PLAN_SIZE 0x000C0000u /* 768 KB: about 16 000 samples of 6 joints */
#define RIG_PLAN_FIRST_SECTOR 6u

/* The samples the image queues ahead (RIG_SAMPLE_FIFO_CAPACITY of its build,
 * cmake/arm-none-eabi.cmake): a plan whose stop reserve needs more is refused, by rig-image
 * before flashing and by the generator at boot. */
#define RIG_STM32F4_SAMPLE_FIFO_CAPACITY 512u

#endif
