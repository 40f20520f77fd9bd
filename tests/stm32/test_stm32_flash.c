/* The flash driver (firmware/ports/stm32f4/drivers/stm32f4_flash.c) on the register model of
 * tests/stm32/flash_model.c: the plan partition's erase and programming as RM0090 section 3.6
 * describes them, and each way they fail, QEMU's (programming ignored) among them. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "flash_model.h"
#include "stm32f4_flash.h"

#define PLAN 0x08040000u /* sector 6, the plan partition's first */
#define PLAN_OFFSET (PLAN - STM32F4_FLASH_MEMORY_BASE)

static flash_model *model;
static stm32f4_flash flash;

static int setup(void **state)
{
    (void)state;
    model = malloc(sizeof *model);
    flash_model_reset(model);
    model->watch_from = PLAN_OFFSET;
    model->watch_to = PLAN_OFFSET + 4096u;
    flash = (stm32f4_flash){.regs = &model->regs, .memory = model->array, .wait_polls = 100u,
                            .on_wait = flash_model_on_wait, .user = model};
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    free(model);
    return 0;
}

static void sectors_are_the_parts(void **state)
{
    (void)state;
    assert_int_equal(stm32f4_flash_sector_of(0x08000000u), 0);
    assert_int_equal(stm32f4_flash_sector_of(0x0800FFFFu), 3);
    assert_int_equal(stm32f4_flash_sector_of(0x08010000u), 4);
    assert_int_equal(stm32f4_flash_sector_of(0x08020000u), 5);
    assert_int_equal(stm32f4_flash_sector_of(PLAN), 6);
    assert_int_equal(stm32f4_flash_sector_of(0x080FFFFFu), 11);
    assert_int_equal(stm32f4_flash_sector_of(0x08100000u), -1);
    assert_int_equal(stm32f4_flash_sector_of(0x07FFFFFFu), -1);
    assert_int_equal(stm32f4_flash_sector_address(6), PLAN);
}

static void erase_and_program_round_trip(void **state)
{
    (void)state;
    uint32_t status;
    memset(model->cells + PLAN_OFFSET, 0x00, 4096); /* an old plan */
    memcpy(model->array + PLAN_OFFSET, model->cells + PLAN_OFFSET, 4096);
    assert_int_equal(stm32f4_flash_erase_sector(&flash, 6, &status), STM32F4_FLASH_OK);
    assert_int_equal(model->erases, 1);
    assert_int_equal(model->regs.CR & (3u << 8), STM32F4_FLASH_CR_PSIZE_X8); /* locked: CR reset */
    uint8_t data[1000];
    for (unsigned i = 0; i < sizeof data; i++) data[i] = (uint8_t)(i * 7u + 3u);
    /* Two chunks with an odd boundary, as the link's chunks arrive. */
    assert_int_equal(stm32f4_flash_program(&flash, PLAN, data, 333, &status), STM32F4_FLASH_OK);
    assert_int_equal(stm32f4_flash_program(&flash, PLAN + 333, data + 333, 667, &status),
                     STM32F4_FLASH_OK);
    assert_memory_equal(model->cells + PLAN_OFFSET, data, sizeof data);
    assert_int_equal(model->cells[PLAN_OFFSET + 1000], 0xFF);
    assert_true(model->regs.CR & STM32F4_FLASH_CR_LOCK); /* locked again after each */
}

static void programming_cannot_set_bits(void **state)
{
    (void)state;
    uint32_t status;
    memset(model->cells + PLAN_OFFSET, 0x0F, 16); /* not erased */
    memcpy(model->array + PLAN_OFFSET, model->cells + PLAN_OFFSET, 16);
    const uint8_t data[4] = {0xF0, 0xFF, 0x0F, 0x00};
    assert_int_equal(stm32f4_flash_program(&flash, PLAN, data, 4, &status),
                     STM32F4_FLASH_ERR_VERIFY);
    assert_int_equal(model->cells[PLAN_OFFSET], 0x00); /* 0x0F & 0xF0 */
}

static void emulator_ignores_programming(void **state)
{
    (void)state;
    uint32_t status;
    model->ignore_programming = true; /* QEMU's netduinoplus2 */
    const uint8_t data[4] = {1, 2, 3, 4};
    assert_int_equal(stm32f4_flash_program(&flash, PLAN, data, 4, &status),
                     STM32F4_FLASH_ERR_VERIFY);
    memset(model->cells + PLAN_OFFSET, 0x00, 16); /* QEMU's unprogrammed flash reads 0 */
    memcpy(model->array + PLAN_OFFSET, model->cells + PLAN_OFFSET, 16);
    assert_int_equal(stm32f4_flash_erase_sector(&flash, 6, &status), STM32F4_FLASH_ERR_VERIFY);
}

static void failures_are_named(void **state)
{
    (void)state;
    uint32_t status;
    model->locked_out = true; /* a wrong key earlier: CR stays locked until reset */
    assert_int_equal(stm32f4_flash_erase_sector(&flash, 6, &status), STM32F4_FLASH_ERR_LOCKED);
    model->locked_out = false;

    model->regs.SR |= STM32F4_FLASH_SR_BSY;
    model->busy_steps = 1000u; /* longer than the driver's bound of 100 polls */
    assert_int_equal(stm32f4_flash_erase_sector(&flash, 6, &status), STM32F4_FLASH_ERR_TIMEOUT);
    flash_model_reset(model);
    model->watch_from = PLAN_OFFSET;
    model->watch_to = PLAN_OFFSET + 4096u;

    model->write_protected = 1u << 6; /* option bytes protect sector 6 */
    memset(model->cells + PLAN_OFFSET, 0x00, 16);
    memcpy(model->array + PLAN_OFFSET, model->cells + PLAN_OFFSET, 16);
    assert_int_equal(stm32f4_flash_erase_sector(&flash, 6, &status), STM32F4_FLASH_ERR_STATUS);
    assert_int_equal(status, STM32F4_FLASH_SR_WRPERR);
    assert_int_equal(model->cells[PLAN_OFFSET], 0x00); /* nothing erased */

    assert_int_equal(stm32f4_flash_erase_sector(&flash, 12, &status), STM32F4_FLASH_ERR_ARGUMENT);
    const uint8_t data[8] = {0};
    assert_int_equal(stm32f4_flash_program(&flash, 0x080FFFFCu, data, 8, &status),
                     STM32F4_FLASH_ERR_ARGUMENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(sectors_are_the_parts, setup, teardown),
        cmocka_unit_test_setup_teardown(erase_and_program_round_trip, setup, teardown),
        cmocka_unit_test_setup_teardown(programming_cannot_set_bits, setup, teardown),
        cmocka_unit_test_setup_teardown(emulator_ignores_programming, setup, teardown),
        cmocka_unit_test_setup_teardown(failures_are_named, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
