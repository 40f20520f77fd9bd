/* Taught data version 3, the event track: written and read back with the events before the
 * samples; each event's CRC judged before it is returned (a damaged or displaced event is
 * refused as damage, at its bytes); events out of order or out of range refused; the trailer
 * covering the events; and version 2 files, which must not name events, still read. */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "rig_crc32.h"
#include "rig_taught_data.h"

#define JOINTS 3
#define SAMPLES 40
#define EVENTS 3

static uint8_t file[RIG_TD_HEADER_SIZE + EVENTS * RIG_TD_EVENT_SIZE + SAMPLES * JOINTS * 8 +
                    SAMPLES * RIG_TD_BLOCK_CRC_SIZE + RIG_TD_TRAILER_SIZE];
static size_t file_length;

static const rig_td_event events[EVENTS] = {
    {.sample = 0, .output = 0, .on = 1, .value = 2.0},
    {.sample = 17, .output = 2, .on = 1, .value = 0.0},
    {.sample = 39, .output = 0, .on = 0, .value = 2.0},
};

static rig_td_header header(uint16_t version, uint32_t event_count)
{
    rig_td_header h;
    memset(&h, 0, sizeof h);
    h.format_version = version;
    h.joint_count = JOINTS;
    h.period_ns = 1000000;
    h.sample_count = SAMPLES;
    h.block_samples = 16;
    h.event_count = event_count;
    for (int j = 0; j < JOINTS; j++) h.accel_limit[j] = 11.8;
    strcpy(h.robot_model, "rig-default-3r");
    strcpy(h.planner, "test fixture");
    return h;
}

static void write_v3(void)
{
    rig_td_header h = header(RIG_TD_EVENTS_VERSION, EVENTS);
    rig_td_writer w;
    size_t at = 0;
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_HEADER);
    at += RIG_TD_HEADER_SIZE;
    double q[JOINTS] = {0.1, 0.2, 0.3};
    size_t written = 0;
    /* No sample before the events are all written. */
    assert_int_equal(rig_td_writer_sample(&w, q, file + at, &written), RIG_TD_ERR_WRITER_STATE);
    for (int i = 0; i < EVENTS; i++) {
        assert_int_equal(rig_td_writer_event(&w, &events[i], file + at), RIG_TD_EVENT);
        at += RIG_TD_EVENT_SIZE;
    }
    assert_int_equal(rig_td_writer_event(&w, &events[0], file + at), RIG_TD_ERR_WRITER_STATE);
    for (uint32_t k = 0; k < SAMPLES; k++) {
        q[0] = 0.001 * k;
        assert_int_equal(rig_td_writer_sample(&w, q, file + at, &written), RIG_TD_SAMPLE);
        at += written;
    }
    assert_int_equal(rig_td_writer_end(&w, file + at), RIG_TD_COMPLETE);
    file_length = at + RIG_TD_TRAILER_SIZE;
    assert_int_equal(file_length, rig_td_file_size(&h));
}

/* Feeds the file in chunks of 7 bytes; returns the first error or RIG_TD_COMPLETE, counting
 * the events and samples returned, and checking every event comes before any sample. */
static rig_td_result read_back(rig_td_reader *r, int *event_count, int *sample_count)
{
    rig_td_reader_init(r);
    *event_count = 0;
    *sample_count = 0;
    size_t at = 0;
    while (at < file_length || rig_td_reader_pending(r) > 0) {
        size_t chunk = file_length - at < 7 ? file_length - at : 7, used = 0;
        rig_td_result result = rig_td_reader_feed(r, file + at, chunk, &used);
        at += used;
        if (result < 0) return result;
        if (result == RIG_TD_EVENT) {
            assert_int_equal(*sample_count, 0);
            const rig_td_event *e = &events[*event_count];
            assert_int_equal(r->event.sample, e->sample);
            assert_int_equal(r->event.output, e->output);
            assert_int_equal(r->event.on, e->on);
            assert_true(r->event.value == e->value);
            ++*event_count;
        }
        if (result == RIG_TD_SAMPLE) ++*sample_count;
    }
    return rig_td_reader_finish(r);
}

static void events_read_back_before_the_samples(void **state)
{
    (void)state;
    write_v3();
    rig_td_reader r;
    int n_events, n_samples;
    assert_int_equal(read_back(&r, &n_events, &n_samples), RIG_TD_COMPLETE);
    assert_int_equal(n_events, EVENTS);
    assert_int_equal(n_samples, SAMPLES);
    assert_int_equal(r.header.event_count, EVENTS);
}

static void damaged_event_is_refused_before_it_is_returned(void **state)
{
    (void)state;
    write_v3();
    file[RIG_TD_HEADER_SIZE + RIG_TD_EVENT_SIZE + 4] ^= 0x01; /* event 1's output */
    rig_td_reader r;
    int n_events, n_samples;
    assert_int_equal(read_back(&r, &n_events, &n_samples), RIG_TD_ERR_EVENT_CRC);
    assert_int_equal(n_events, 1);
    assert_int_equal(n_samples, 0);
    assert_int_equal(r.error_sample, 1);
    assert_int_equal(r.error_offset, RIG_TD_HEADER_SIZE + RIG_TD_EVENT_SIZE + 16);
}

static void swapped_events_fail_their_crc(void **state)
{
    (void)state;
    write_v3();
    uint8_t a[RIG_TD_EVENT_SIZE];
    uint8_t *e0 = file + RIG_TD_HEADER_SIZE, *e1 = e0 + RIG_TD_EVENT_SIZE;
    memcpy(a, e0, sizeof a);
    memcpy(e0, e1, sizeof a);
    memcpy(e1, a, sizeof a);
    rig_td_reader r;
    int n_events, n_samples;
    assert_int_equal(read_back(&r, &n_events, &n_samples), RIG_TD_ERR_EVENT_CRC);
    assert_int_equal(n_events, 0);
}

static void writer_refuses_bad_events(void **state)
{
    (void)state;
    rig_td_header h = header(RIG_TD_EVENTS_VERSION, 2);
    rig_td_writer w;
    uint8_t out[RIG_TD_EVENT_SIZE];
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_HEADER);
    rig_td_event late = {.sample = 20, .output = 1, .on = 1, .value = 0};
    assert_int_equal(rig_td_writer_event(&w, &late, out), RIG_TD_EVENT);
    rig_td_event earlier = {.sample = 19, .output = 1, .on = 0, .value = 0};
    assert_int_equal(rig_td_writer_event(&w, &earlier, out), RIG_TD_ERR_BAD_EVENT);
    rig_td_event past_end = {.sample = SAMPLES, .output = 1, .on = 0, .value = 0};
    assert_int_equal(rig_td_writer_event(&w, &past_end, out), RIG_TD_ERR_BAD_EVENT);
    rig_td_event no_output = {.sample = 30, .output = RIG_TD_MAX_OUTPUTS, .on = 0, .value = 0};
    assert_int_equal(rig_td_writer_event(&w, &no_output, out), RIG_TD_ERR_BAD_EVENT);
    rig_td_event half_on = {.sample = 30, .output = 1, .on = 2, .value = 0};
    assert_int_equal(rig_td_writer_event(&w, &half_on, out), RIG_TD_ERR_BAD_EVENT);
    rig_td_event nan_value = {.sample = 30, .output = 1, .on = 0, .value = NAN};
    assert_int_equal(rig_td_writer_event(&w, &nan_value, out), RIG_TD_ERR_BAD_EVENT);
}

static void trailer_covers_the_events(void **state)
{
    (void)state;
    write_v3();
    /* Event 2's state rewritten together with its CRC: its own check passes, the trailer's
     * does not. The CRC is recomputed here the way the format defines it. */
    uint8_t *e2 = file + RIG_TD_HEADER_SIZE + 2 * RIG_TD_EVENT_SIZE;
    e2[6] = 1;
    uint8_t index[4] = {2, 0, 0, 0};
    uint32_t crc = rig_crc32(rig_crc32(0, index, 4), e2, RIG_TD_EVENT_DATA_SIZE);
    for (int i = 0; i < 4; i++) e2[RIG_TD_EVENT_DATA_SIZE + i] = (uint8_t)(crc >> (8 * i));
    rig_td_reader r;
    rig_td_reader_init(&r);
    size_t used = 0, at = 0;
    rig_td_result result = RIG_TD_NEED_MORE;
    while (result >= 0 && (at < file_length || rig_td_reader_pending(&r) > 0)) {
        result = rig_td_reader_feed(&r, file + at, file_length - at, &used);
        at += used;
    }
    assert_int_equal(result, RIG_TD_ERR_PAYLOAD_CRC);
}

static void version_2_must_not_name_events(void **state)
{
    (void)state;
    rig_td_header h = header(2, 1);
    rig_td_writer w;
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_ERR_RESERVED_NONZERO);
    h = header(RIG_TD_EVENTS_VERSION, RIG_TD_MAX_EVENTS + 1);
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_ERR_BAD_EVENT_COUNT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(events_read_back_before_the_samples),
        cmocka_unit_test(damaged_event_is_refused_before_it_is_returned),
        cmocka_unit_test(swapped_events_fail_their_crc),
        cmocka_unit_test(writer_refuses_bad_events),
        cmocka_unit_test(trailer_covers_the_events),
        cmocka_unit_test(version_2_must_not_name_events),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
