/* The Comedi HAL over a stand-in comedilib (a function table, rig_comedi_lib.h): a board
 * described in a struct, every instruction it is given recorded. This is where the counter
 * set-up and the unwrapping are tested (comedi_test, the kernel's test driver, has no
 * counters); the kernel path itself is tested in the VM (comedi_test.py). */
#include <errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "rig_comedi_hal.h"

#define MAX_SUBDEVICES 4
#define assert_near(a, b, tolerance) assert_true(fabs((a) - (b)) <= (tolerance))
#define MAX_LOG 256

typedef struct fake_subdevice {
    int type;
    int channels;
    int flags;
    lsampl_t maxdata;
    int n_ranges;
    comedi_range range[3];
    lsampl_t value[8]; /* what a read returns, per channel */
    lsampl_t written[8];
    int writes[8];
} fake_subdevice;

typedef struct fake_board {
    int subdevices;
    fake_subdevice sub[MAX_SUBDEVICES];
    int open_errno;    /* comedi_open fails with this */
    int lock_errno;    /* comedi_lock fails with this */
    lsampl_t refused_config; /* an INSN_CONFIG id the board refuses (EINVAL), 0: none */
    int fail_lists;    /* do_insnlist fails (ENODEV): the card went away */
    int softcal_ok;
    comedi_polynomial_t softcal;
    int locked[MAX_SUBDEVICES];
    lsampl_t config_log[MAX_LOG][3];
    unsigned config_sub[MAX_LOG];
    int configs;
    int zero_lists; /* do_insnlist calls that wrote every AO channel */
    int error;
} fake_board;

static fake_board board;
static comedi_t *const device_handle = (comedi_t *)&board;

static comedi_t *fake_open(const char *path)
{
    (void)path;
    if (board.open_errno) {
        board.error = board.open_errno;
        return NULL;
    }
    return device_handle;
}
static int fake_close(comedi_t *d) { (void)d; return 0; }
static int fake_lock(comedi_t *d, unsigned s)
{
    (void)d;
    if (board.lock_errno) {
        board.error = board.lock_errno;
        return -1;
    }
    board.locked[s] = 1;
    return 0;
}
static int fake_unlock(comedi_t *d, unsigned s) { (void)d; board.locked[s] = 0; return 0; }
static int fake_n_subdevices(comedi_t *d) { (void)d; return board.subdevices; }
static int fake_type(comedi_t *d, unsigned s) { (void)d; return board.sub[s].type; }
static int fake_find(comedi_t *d, int type, unsigned start)
{
    (void)d;
    for (int s = (int)start; s < board.subdevices; s++) {
        if (board.sub[s].type == type) return s;
    }
    board.error = ENODEV;
    return -1;
}
static int fake_flags(comedi_t *d, unsigned s) { (void)d; return board.sub[s].flags; }
static int fake_channels(comedi_t *d, unsigned s) { (void)d; return board.sub[s].channels; }
static int fake_n_ranges(comedi_t *d, unsigned s, unsigned c) { (void)d; (void)c; return board.sub[s].n_ranges; }
static comedi_range *fake_range(comedi_t *d, unsigned s, unsigned c, unsigned r)
{
    (void)d;
    (void)c;
    return r < (unsigned)board.sub[s].n_ranges ? &board.sub[s].range[r] : NULL;
}
static lsampl_t fake_maxdata(comedi_t *d, unsigned s, unsigned c) { (void)d; (void)c; return board.sub[s].maxdata; }
static int fake_softcal(comedi_t *d, unsigned s, unsigned c, unsigned r,
                        enum comedi_conversion_direction direction, comedi_polynomial_t *p)
{
    (void)d; (void)s; (void)c; (void)r; (void)direction;
    if (!board.softcal_ok) return -1;
    *p = board.softcal;
    return 0;
}
static int run_insn(const comedi_insn *insn)
{
    fake_subdevice *s = &board.sub[insn->subdev];
    unsigned channel = CR_CHAN(insn->chanspec);
    switch (insn->insn) {
    case INSN_WRITE:
        s->written[channel] = insn->data[0];
        s->writes[channel]++;
        return 1;
    case INSN_READ:
        insn->data[0] = s->value[channel];
        return 1;
    case INSN_CONFIG:
        if (board.configs < MAX_LOG) {
            for (unsigned k = 0; k < 3; k++) {
                board.config_log[board.configs][k] = k < insn->n ? insn->data[k] : 0;
            }
            board.config_sub[board.configs++] = insn->subdev;
        }
        if (board.refused_config && insn->data[0] == board.refused_config) {
            board.error = EINVAL;
            return -1;
        }
        return (int)insn->n;
    default:
        return -1;
    }
}
static int fake_insnlist(comedi_t *d, comedi_insnlist *list)
{
    (void)d;
    if (board.fail_lists) {
        board.error = ENODEV;
        return -1;
    }
    for (unsigned k = 0; k < list->n_insns; k++) run_insn(&list->insns[k]);
    if (list->n_insns > 0 && list->insns[0].insn == INSN_WRITE &&
        list->n_insns == (unsigned)board.sub[list->insns[0].subdev].channels) {
        board.zero_lists++;
    }
    return (int)list->n_insns;
}
static int fake_insn(comedi_t *d, comedi_insn *insn) { (void)d; return run_insn(insn); }
static int fake_errno(void) { return board.error; }

static const rig_comedi_lib fake_lib = {
    .open = fake_open, .close = fake_close, .lock = fake_lock, .unlock = fake_unlock,
    .get_n_subdevices = fake_n_subdevices, .get_subdevice_type = fake_type,
    .find_subdevice_by_type = fake_find, .get_subdevice_flags = fake_flags,
    .get_n_channels = fake_channels, .get_n_ranges = fake_n_ranges, .get_range = fake_range,
    .get_maxdata = fake_maxdata, .softcal_converter = fake_softcal,
    .do_insnlist = fake_insnlist, .do_insn = fake_insn, .last_errno = fake_errno,
};

/* A PCI-6229-like board: AO (4 channels, +/-10 V and +/-5 V, 16 bits), AI (8 channels), two
 * 32-bit counters of three channels (count, load A, load B). */
static void board_6229(void)
{
    memset(&board, 0, sizeof board);
    board.subdevices = 4;
    fake_subdevice analog = {.channels = 4, .maxdata = 0xFFFF, .n_ranges = 2,
                             .range = {{-10.0, 10.0, UNIT_volt}, {-5.0, 5.0, UNIT_volt}}};
    board.sub[0] = analog;
    board.sub[0].type = COMEDI_SUBD_AO;
    board.sub[1] = analog;
    board.sub[1].type = COMEDI_SUBD_AI;
    board.sub[1].channels = 8;
    fake_subdevice counter = {.type = COMEDI_SUBD_COUNTER, .channels = 3,
                              .maxdata = 0xFFFFFFFFu, .n_ranges = 1,
                              .range = {{0.0, 1.0, UNIT_none}}};
    board.sub[2] = counter;
    board.sub[3] = counter;
}

static rig_comedi_config encoder_config(void)
{
    rig_comedi_config c;
    memset(&c, 0, sizeof c);
    strcpy(c.device, "/dev/comedi0");
    c.ao_subdevice = RIG_COMEDI_FIND;
    c.ao_range = RIG_COMEDI_FIND;
    c.feedback = RIG_COMEDI_FEEDBACK_COUNTER;
    c.joint_count = 2;
    for (unsigned j = 0; j < 2; j++) {
        c.joint[j].ao_channel = j;
        c.joint[j].sign = 1;
        c.joint[j].volts_limit = 5.0;
        c.joint[j].counter_subdevice = RIG_COMEDI_FIND;
        c.joint[j].counts_per_rad = 10000.0;
    }
    c.joint[1].position_at_open = 0.5;
    return c;
}

static int ao_writes(void)
{
    int n = 0;
    for (int c = 0; c < 4; c++) n += board.sub[0].writes[c];
    return n;
}

static void counter_set_up_is_quadrature_x4_from_zero(void **state)
{
    (void)state;
    board_6229();
    rig_comedi_config config = encoder_config();
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_OK);
    const lsampl_t want[5][3] = {
        {INSN_CONFIG_RESET, 0, 0},
        {INSN_CONFIG_SET_GATE_SRC, 0, NI_GPCT_DISABLED_GATE_SELECT},
        {INSN_CONFIG_SET_GATE_SRC, 1, NI_GPCT_DISABLED_GATE_SELECT},
        {INSN_CONFIG_SET_COUNTER_MODE,
         NI_GPCT_COUNTING_MODE_QUADRATURE_X4_BITS | NI_GPCT_COUNTING_DIRECTION_HW_UP_DOWN_BITS, 0},
        {INSN_CONFIG_ARM, NI_GPCT_ARM_IMMEDIATE, 0}};
    assert_int_equal(board.configs, 10);
    for (int k = 0; k < 10; k++) {
        assert_int_equal(board.config_sub[k], k < 5 ? 2 : 3);
        assert_memory_equal(board.config_log[k], want[k % 5], sizeof want[0]);
    }
    for (int s = 2; s <= 3; s++) {
        for (int c = 0; c < 3; c++) {
            assert_int_equal(board.sub[s].writes[c], 1); /* count and load registers: 0 */
            assert_int_equal(board.sub[s].written[c], 0);
        }
    }
    assert_true(board.locked[0] && board.locked[2] && board.locked[3]);
    assert_false(board.locked[1]);
    assert_int_equal(board.zero_lists, 1); /* 0 V on every AO channel at open */
    rig_comedi_hal_close(&hal);
    assert_false(board.locked[0] || board.locked[2] || board.locked[3]);
}

static void counter_readings_unwrap_across_the_32_bit_wrap(void **state)
{
    (void)state;
    board_6229();
    rig_comedi_config config = encoder_config();
    config.joint[1].counts_per_rad = -10000.0; /* this encoder counts against its joint */
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_OK);
    rig_hal h = rig_comedi_hal_as_hal(&hal);
    const lsampl_t raw[] = {0u, 0xFFFFFFF0u, 0x10u, 0x7FFFFFF0u, 0xFFFFFFF0u};
    const int64_t count[] = {0, -16, 16, 0x7FFFFFF0, (int64_t)0xFFFFFFF0u};
    for (size_t k = 0; k < sizeof raw / sizeof raw[0]; k++) {
        board.sub[2].value[0] = raw[k];
        board.sub[3].value[0] = raw[k];
        rig_hal_feedback fb;
        assert_int_equal(h.ops->read_feedback(h.context, &fb), RIG_HAL_OK);
        assert_int_equal(fb.fresh_mask, 3u);
        assert_near(rig_pos_to_rad(fb.position[0]), (double)count[k] / 10000.0, 0.5 / RIG_POS_ONE_RAD + 1e-12);
        assert_near(rig_pos_to_rad(fb.position[1]), 0.5 - (double)count[k] / 10000.0, 0.5 / RIG_POS_ONE_RAD + 1e-12);
    }
    rig_comedi_hal_close(&hal);
}

static void encoder_on_a_16_bit_counter_unwraps_both_ways(void **state)
{
    (void)state;
    rig_comedi_encoder e;
    assert_int_equal(rig_comedi_encoder_init(&e, 0xFFFF, 1000.0, -1.0), 0);
    int64_t truth = 0;
    uint32_t raw = 0;
    const int steps[] = {30000, 30000, 30000, -32000, -32000, -32000, -32000, 5};
    for (size_t k = 0; k < sizeof steps / sizeof steps[0]; k++) {
        truth += steps[k];
        raw = (uint32_t)((raw + 65536u + (uint32_t)(steps[k] + 65536)) % 65536u);
        assert_near(rig_comedi_encoder_update(&e, raw), -1.0 + (double)truth / 1000.0,
                            1e-12);
    }
    assert_int_equal(rig_comedi_encoder_init(&e, 0xFFFF, 0.0, 0.0), -1);
    assert_int_equal(rig_comedi_encoder_init(&e, 0, 1.0, 0.0), -1);
}

static void a_counter_without_quadrature_is_refused_before_any_output(void **state)
{
    (void)state;
    board_6229();
    board.refused_config = INSN_CONFIG_SET_COUNTER_MODE;
    rig_comedi_config config = encoder_config();
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_ARGUMENT);
    assert_non_null(strstr(hal.error, "/dev/comedi0 subdevice 2 (counter of joint 1)"));
    assert_non_null(strstr(hal.error, "INSN_CONFIG_SET_COUNTER_MODE: EINVAL"));
    assert_non_null(strstr(hal.error, "cannot decode quadrature"));
    assert_int_equal(hal.last_errno, EINVAL);
    assert_int_equal(ao_writes(), 0);
    assert_false(board.locked[0] || board.locked[2]); /* released again */
}

static void a_board_without_counters_is_refused(void **state)
{
    (void)state;
    board_6229();
    board.subdevices = 2;
    rig_comedi_config config = encoder_config();
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_ARGUMENT);
    assert_string_equal(hal.error, "/dev/comedi0: no counter subdevice for joint 1's encoder");
    config.joint[0].counter_subdevice = 1;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_ARGUMENT);
    assert_string_equal(hal.error, "/dev/comedi0: subdevice 1 (joint 1's encoder) is an "
                                   "analog input, not a counter");
    assert_int_equal(ao_writes(), 0);
}

static void ranges_and_channels_the_board_lacks_are_refused(void **state)
{
    (void)state;
    board_6229();
    rig_comedi_config config = encoder_config();
    rig_comedi_hal hal;
    config.joint[1].volts_limit = 12.0;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_ARGUMENT);
    assert_string_equal(hal.error, "/dev/comedi0 subdevice 0 channel 1: no range found that "
                                   "holds joint 2's command (volts_limit plus offset) of -12 "
                                   "to 12 V");
    config = encoder_config();
    config.ao_range = 1;
    config.joint[0].offset_volts = 0.25;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_ARGUMENT);
    assert_non_null(strstr(hal.error, "range 1 (-5 to 5 V) cannot hold joint 1's command"));
    config = encoder_config();
    config.joint[1].ao_channel = 4;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_ARGUMENT);
    assert_string_equal(hal.error, "/dev/comedi0 subdevice 0: joint 2 names channel 4, the "
                                   "subdevice has 4 (0 to 3)");
    assert_int_equal(ao_writes(), 0);
    assert_int_equal(board.configs, 0);
}

static void another_program_holding_the_card_is_ebusy(void **state)
{
    (void)state;
    board_6229();
    board.lock_errno = EBUSY;
    rig_comedi_config config = encoder_config();
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_BUSY);
    assert_non_null(strstr(hal.error, "/dev/comedi0 subdevice 0 (analog output): comedi_lock: "
                                      "EBUSY (Device or resource busy): another program holds it"));
    assert_int_equal(ao_writes(), 0);
    board_6229();
    board.open_errno = ENOENT;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_IO);
    assert_string_equal(hal.error, "/dev/comedi0: cannot open the Comedi device: ENOENT (No "
                                   "such file or directory)");
}

static void the_command_carries_sign_offset_and_the_narrowest_range(void **state)
{
    (void)state;
    board_6229();
    rig_comedi_config config = encoder_config();
    config.joint[0].sign = -1;
    config.joint[0].offset_volts = 0.1;   /* 5.1 V: only +/-10 V holds it */
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_OK);
    assert_int_equal(hal.command[0].range, 0);
    assert_int_equal(hal.command[1].range, 1); /* +/-5 V: twice the resolution */
    rig_hal h = rig_comedi_hal_as_hal(&hal);
    rig_hal_command cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.mode = RIG_OUTPUT_VELOCITY;
    cmd.volts[0] = 2.0f;
    cmd.volts[1] = -4.5f;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_OK);
    comedi_range ten = {-10.0, 10.0, UNIT_volt}, five = {-5.0, 5.0, UNIT_volt};
    assert_int_equal(board.sub[0].written[0], comedi_from_phys(-1.9, &ten, 0xFFFF));
    assert_int_equal(board.sub[0].written[1], comedi_from_phys(-4.5, &five, 0xFFFF));
    cmd.mode = RIG_OUTPUT_POSITION;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_ERR_ARGUMENT);
    rig_comedi_hal_close(&hal);
    /* Close: 0 V on every channel, the two unused ones included. */
    for (int c = 0; c < 4; c++) {
        assert_int_equal(board.sub[0].written[c], comedi_from_phys(0.0, c == 1 ? &five : &ten, 0xFFFF));
    }
    assert_int_equal(board.zero_lists, 2);
}

static void a_soft_calibrated_board_converts_with_its_polynomial(void **state)
{
    (void)state;
    board_6229();
    board.sub[0].flags = SDF_SOFT_CALIBRATED;
    rig_comedi_config config = encoder_config();
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_ERR_ARGUMENT);
    assert_non_null(strstr(hal.error, "comedi_soft_calibrate"));
    board.softcal_ok = 1;
    board.softcal = (comedi_polynomial_t){.coefficients = {32790.0, 6550.0}, .order = 1};
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_OK);
    rig_hal h = rig_comedi_hal_as_hal(&hal);
    rig_hal_command cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.mode = RIG_OUTPUT_VELOCITY;
    cmd.volts[0] = 1.0f;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_OK);
    assert_int_equal(board.sub[0].written[0], 32790u + 6550u);
    assert_int_equal(board.sub[0].written[1], 32790u);
    rig_comedi_hal_close(&hal);
}

static void a_card_that_goes_away_is_an_io_error_with_0_v_attempted(void **state)
{
    (void)state;
    board_6229();
    rig_comedi_config config = encoder_config();
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_OK);
    rig_hal h = rig_comedi_hal_as_hal(&hal);
    board.fail_lists = 1;
    rig_hal_feedback fb;
    assert_int_equal(h.ops->read_feedback(h.context, &fb), RIG_HAL_ERR_IO);
    assert_string_equal(hal.error, "/dev/comedi0 subdevice 2 channel 0: reading feedback: "
                                   "ENODEV (No such device)");
    assert_int_equal(hal.io_errors, 1);
    rig_hal_command cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.mode = RIG_OUTPUT_VELOCITY;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_ERR_IO);
    assert_non_null(strstr(hal.error, "reading feedback")); /* the first failure is kept */
    rig_comedi_hal_close(&hal);
}

static int timeouts;
static void written(void *user) { (void)user; }
static int no_answer(void *user) { (void)user; timeouts++; return -1; }

static void analog_feedback_scales_and_refuses_saturated_readings(void **state)
{
    (void)state;
    board_6229();
    rig_comedi_config config = encoder_config();
    config.feedback = RIG_COMEDI_FEEDBACK_ANALOG;
    config.ai_subdevice = RIG_COMEDI_FIND;
    config.ai_range = RIG_COMEDI_FIND;
    for (unsigned j = 0; j < 2; j++) {
        config.joint[j].ai_channel = j + 4;
        config.joint[j].ai_volts_per_rad = 3.0;
        config.joint[j].ai_volts_at_zero = 0.5;
        config.joint[j].position_min = -1.0;
        config.joint[j].position_max = 1.0;
    }
    config.joint[1].position_max = 2.0; /* 6.5 V: needs +/-10 V */
    rig_comedi_hal hal;
    assert_int_equal(rig_comedi_hal_open(&hal, &config, &fake_lib), RIG_HAL_OK);
    assert_int_equal(hal.feedback[0].range, 1);
    assert_int_equal(hal.feedback[1].range, 0);
    rig_hal h = rig_comedi_hal_as_hal(&hal);
    comedi_range five = {-5.0, 5.0, UNIT_volt};
    board.sub[1].value[4] = comedi_from_phys(2.0, &five, 0xFFFF);
    board.sub[1].value[5] = 0xFFFF; /* at the end of its range: no measurement */
    rig_hal_feedback fb;
    assert_int_equal(h.ops->read_feedback(h.context, &fb), RIG_HAL_OK);
    assert_int_equal(fb.fresh_mask, 1u);
    assert_near(rig_pos_to_rad(fb.position[0]), (2.0 - 0.5) / 3.0, 10.0 / 65535.0 / 3.0);
    /* Lockstep: a plant that does not answer leaves the joints stale, unread. */
    hal.hooks = (rig_comedi_hooks){written, no_answer, NULL};
    rig_hal_command cmd;
    memset(&cmd, 0, sizeof cmd);
    cmd.mode = RIG_OUTPUT_VELOCITY;
    assert_int_equal(h.ops->write_command(h.context, &cmd), RIG_HAL_OK);
    assert_int_equal(h.ops->read_feedback(h.context, &fb), RIG_HAL_OK);
    assert_int_equal(fb.fresh_mask, 0u);
    assert_int_equal(timeouts, 1);
    assert_int_equal(hal.lockstep_timeouts, 1);
    rig_comedi_hal_close(&hal);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(counter_set_up_is_quadrature_x4_from_zero),
        cmocka_unit_test(counter_readings_unwrap_across_the_32_bit_wrap),
        cmocka_unit_test(encoder_on_a_16_bit_counter_unwraps_both_ways),
        cmocka_unit_test(a_counter_without_quadrature_is_refused_before_any_output),
        cmocka_unit_test(a_board_without_counters_is_refused),
        cmocka_unit_test(ranges_and_channels_the_board_lacks_are_refused),
        cmocka_unit_test(another_program_holding_the_card_is_ebusy),
        cmocka_unit_test(the_command_carries_sign_offset_and_the_narrowest_range),
        cmocka_unit_test(a_soft_calibrated_board_converts_with_its_polynomial),
        cmocka_unit_test(a_card_that_goes_away_is_an_io_error_with_0_v_attempted),
        cmocka_unit_test(analog_feedback_scales_and_refuses_saturated_readings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
