#ifndef RIG_STM32F4_LAYOUT_H
#define RIG_STM32F4_LAYOUT_H

#include <stdint.h>

#include "rig_divide.h"

/* What the host must know of the STM32F405/407 image: its flash map, its sample FIFO, and how
 * it makes the tick. The flash map (1 MB part): Each partition is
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

/* The core clock the tick counts (stm32f4_clock.h: RIG_STM32_SYSCLK_HZ). */
#define RIG_STM32F4_CORE_HZ 168000000u

/* The SysTick reload for a period, from the core clock (RM0090 section 6.2: the processor
 * clock, or HCLK/8 where the reload would not fit 24 bits). Returns 0 with the reload value and
 * whether it counts the core clock, or -1 if the period is not a whole number of those clocks
 * (the tick would drift from the plan's time) or does not fit: rig-image refuses such a device
 * before flashing, the generator at boot. */
static inline int rig_stm32f4_systick_reload(uint32_t core_hz, uint32_t period_ns,
                                             uint32_t *reload, int *core_clock)
{
    uint32_t rest;
    uint64_t cycles = rig_divide_u64((uint64_t)core_hz * period_ns, 1000000000u, &rest);
    if (rest != 0u) return -1;
    *core_clock = 1;
    if (cycles - 1u > 0x00FFFFFFu) {
        if (cycles % 8u != 0u || cycles / 8u - 1u > 0x00FFFFFFu) return -1;
        cycles /= 8u;
        *core_clock = 0;
    }
    if (cycles < 2u) return -1;
    *reload = (uint32_t)(cycles - 1u); /* the counter runs reload..0: reload + 1 clocks */
    return 0;
}

#endif
