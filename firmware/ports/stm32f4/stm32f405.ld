/* STM32F405/407: the firmware partition of the flash map in rig_stm32f4_layout.h (keep the two
 * in step), and 128 KB of SRAM1+SRAM2 (RM0090 section 2.3.1). Nothing goes in the 64 KB CCM:
 * QEMU's netduinoplus2 does not model it (a BusFault there). */
ENTRY(rig_reset_handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 128K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

/* The main stack sits at the top of RAM; the linker refuses an image whose static data leave
 * less than this (checked against -fstack-usage in docs/firmware.md). */
rig_stack_size = 8K;

SECTIONS
{
  .isr_vector : {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .ARM.exidx : {
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
  } > FLASH

  /* Initialised data: stored after the code, copied to RAM by the reset handler. */
  rig_data_load = LOADADDR(.data);
  .data : {
    . = ALIGN(4);
    rig_data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    rig_data_end = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) : {
    . = ALIGN(4);
    rig_bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    rig_bss_end = .;
  } > RAM

  /* Kept across a reset (neither copied nor zeroed): what the last boot's fatal path saw, for
   * the next boot to report. */
  .noinit (NOLOAD) : {
    . = ALIGN(4);
    *(.noinit .noinit.*)
  } > RAM

  rig_stack_top = ORIGIN(RAM) + LENGTH(RAM);
  ASSERT(ADDR(.noinit) + SIZEOF(.noinit) + rig_stack_size <= rig_stack_top,
         "static RAM leaves no room for the stack")

  /* newlib's sbrk is never linked (no heap): end marks where static data stop. */
  end = rig_bss_end;
}
