/* The event cursor (firmware/core/rig_events.h): events fire, in order, once the position
 * reaches their sample, through the HAL's output op when it has one and without it when it
 * has not (NULL-safe); pushes out of order, past the capacity or after firing are refused;
 * the end drops what is left and switches every output that is on off, once. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "rig_events.h"

static int calls;
static uint16_t last_output;
static bool last_on;
static double last_value;

static int record_output(void *context, uint16_t output, bool on, double value)
{
    (void)context;
    calls++;
    last_output = output;
    last_on = on;
    last_value = value;
    return 0;
}

static const rig_hal_output_ops outputs = {.set_output = record_output};

static void fire_in_order_at_their_samples(void **state)
{
    (void)state;
    rig_events ev;
    rig_events_init(&ev);
    rig_hal hal = {.ops = NULL, .context = NULL, .outputs = &outputs};
    const rig_td_event a = {.sample = 10, .output = 0, .on = 1, .value = 2.5};
    const rig_td_event b = {.sample = 10, .output = 2, .on = 1, .value = 0};
    const rig_td_event c = {.sample = 30, .output = 0, .on = 0, .value = 2.5};
    assert_int_equal(rig_events_push(&ev, &a), 0);
    assert_int_equal(rig_events_push(&ev, &b), 0);
    assert_int_equal(rig_events_push(&ev, &c), 0);
    calls = 0;
    assert_int_equal(rig_events_advance(&ev, 9u, &hal), 0);
    assert_int_equal(calls, 0);
    assert_int_equal(rig_events_advance(&ev, 10u, &hal), 2);
    assert_int_equal(calls, 2);
    assert_int_equal(ev.outputs, 0x5);
    assert_int_equal(last_output, 2);
    assert_true(last_on);
    assert_int_equal(rig_events_advance(&ev, 29u, &hal), 0);
    assert_int_equal(rig_events_advance(&ev, 30u, &hal), 1);
    assert_int_equal(last_output, 0);
    assert_false(last_on);
    assert_true(last_value == 2.5);
    assert_int_equal(ev.outputs, 0x4);
    /* No push once firing has begun: the table is the plan's. */
    assert_int_equal(rig_events_push(&ev, &c), -1);
    /* The end switches output 2, still on, off; once. */
    calls = 0;
    assert_int_equal(rig_events_end(&ev, &hal), 1);
    assert_int_equal(calls, 1);
    assert_int_equal(last_output, 2);
    assert_false(last_on);
    assert_int_equal(ev.outputs, 0);
    assert_int_equal(rig_events_end(&ev, &hal), 0);
    assert_int_equal(calls, 1);
}

static void end_drops_what_is_left(void **state)
{
    (void)state;
    rig_events ev;
    rig_events_init(&ev);
    rig_hal hal = {.ops = NULL, .context = NULL, .outputs = &outputs};
    const rig_td_event on = {.sample = 5, .output = 1, .on = 1, .value = 0};
    const rig_td_event off = {.sample = 50, .output = 1, .on = 0, .value = 0};
    assert_int_equal(rig_events_push(&ev, &on), 0);
    assert_int_equal(rig_events_push(&ev, &off), 0);
    assert_int_equal(rig_events_advance(&ev, 20u, &hal), 1);
    assert_int_equal(rig_events_end(&ev, &hal), 1);
    assert_int_equal(ev.dropped, 1);
    assert_int_equal(rig_events_advance(&ev, 60u, &hal), 0); /* ended: nothing more fires */
    assert_int_equal(ev.outputs, 0);
}

static void a_back_end_without_outputs_still_records_them(void **state)
{
    (void)state;
    rig_events ev;
    rig_events_init(&ev);
    rig_hal hal = {.ops = NULL, .context = NULL, .outputs = NULL};
    const rig_td_event on = {.sample = 0, .output = 15, .on = 1, .value = 0};
    assert_int_equal(rig_events_push(&ev, &on), 0);
    calls = 0;
    assert_int_equal(rig_events_advance(&ev, 0u, &hal), 1);
    assert_int_equal(ev.outputs, 0x8000);
    assert_int_equal(calls, 0);
    static const rig_hal_output_ops none = {.set_output = NULL};
    hal.outputs = &none;
    assert_int_equal(rig_events_end(&ev, &hal), 1);
    assert_int_equal(ev.outputs, 0);
}

static void refuses_what_it_cannot_keep(void **state)
{
    (void)state;
    rig_events ev;
    rig_events_init(&ev);
    const rig_td_event late = {.sample = 8, .output = 0, .on = 1, .value = 0};
    const rig_td_event early = {.sample = 7, .output = 0, .on = 0, .value = 0};
    const rig_td_event no_such = {.sample = 9, .output = RIG_TD_MAX_OUTPUTS, .on = 0, .value = 0};
    assert_int_equal(rig_events_push(&ev, &late), 0);
    assert_int_equal(rig_events_push(&ev, &early), -1);
    assert_int_equal(rig_events_push(&ev, &no_such), -1);
    for (uint32_t i = 1; i < RIG_EVENT_CAPACITY; i++) {
        assert_int_equal(rig_events_push(&ev, &late), 0);
    }
    assert_int_equal(rig_events_push(&ev, &late), -1);
    assert_int_equal(ev.count, RIG_EVENT_CAPACITY);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fire_in_order_at_their_samples),
        cmocka_unit_test(end_drops_what_is_left),
        cmocka_unit_test(a_back_end_without_outputs_still_records_them),
        cmocka_unit_test(refuses_what_it_cannot_keep),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
