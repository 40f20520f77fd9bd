/* The taught-data format: round trip through the writer and the incremental reader, and one
 * distinct refusal for every kind of bad input. */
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
#define SAMPLES 50
#define FILE_SIZE (RIG_TD_HEADER_SIZE + SAMPLES * JOINTS * 8 + RIG_TD_TRAILER_SIZE)

static uint8_t file[FILE_SIZE + 16];

static rig_td_header sample_header(void)
{
    rig_td_header h;
    memset(&h, 0, sizeof h);
    h.format_version = RIG_TD_FORMAT_VERSION;
    h.joint_count = JOINTS;
    h.period_ns = 1000000;
    h.sample_count = SAMPLES;
    for (int j = 0; j < JOINTS; j++) {
        h.accel_limit[j] = 11.8;
    }
    strcpy(h.robot_model, "paper-3r");
    strcpy(h.planner, "test fixture");
    return h;
}

static double sample_value(uint32_t k, int j)
{
    return 0.1 * (j + 1) * sin(0.05 * (double)k) + 1e-13 * (double)k;
}

static size_t write_file(void)
{
    rig_td_header h = sample_header();
    rig_td_writer w;
    size_t at = 0;
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_HEADER);
    at += RIG_TD_HEADER_SIZE;
    for (uint32_t k = 0; k < SAMPLES; k++) {
        double q[JOINTS];
        for (int j = 0; j < JOINTS; j++) q[j] = sample_value(k, j);
        assert_int_equal(rig_td_writer_sample(&w, q, file + at), RIG_TD_SAMPLE);
        at += JOINTS * 8;
    }
    assert_int_equal(rig_td_writer_end(&w, file + at), RIG_TD_COMPLETE);
    at += RIG_TD_TRAILER_SIZE;
    assert_int_equal(at, FILE_SIZE);
    return at;
}

static void put_u16(size_t offset, uint16_t v)
{
    file[offset] = (uint8_t)v;
    file[offset + 1] = (uint8_t)(v >> 8);
}

static void put_u32(size_t offset, uint32_t v)
{
    for (int i = 0; i < 4; i++) file[offset + (size_t)i] = (uint8_t)(v >> (8 * i));
}

static void put_f64(size_t offset, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 8; i++) file[offset + (size_t)i] = (uint8_t)(bits >> (8 * i));
}

/* After a deliberate change, make both CRCs right again so that only the change is wrong. */
static void fix_crcs(void)
{
    put_u32(188, rig_crc32(0, file, 188));
    size_t payload_end = FILE_SIZE - RIG_TD_TRAILER_SIZE;
    put_u32(payload_end, rig_crc32(0, file, payload_end));
}

/* Feeds `length` bytes in chunks of `chunk`; returns the first error or the final result. */
static rig_td_result read_all(rig_td_reader *r, size_t length, size_t chunk, int *samples)
{
    rig_td_reader_init(r);
    size_t at = 0;
    *samples = 0;
    while (at < length) {
        size_t n = length - at < chunk ? length - at : chunk;
        size_t used;
        rig_td_result res = rig_td_reader_feed(r, file + at, n, &used);
        at += used;
        if (res < 0) return res;
        if (res == RIG_TD_SAMPLE) {
            for (int j = 0; j < JOINTS; j++) {
                assert_true(r->sample[j] == sample_value((uint32_t)*samples, j));
            }
            (*samples)++;
        }
    }
    return rig_td_reader_finish(r);
}

static void crc32_matches_the_standard_check_value(void **state)
{
    (void)state;
    assert_int_equal(rig_crc32(0, (const uint8_t *)"123456789", 9), 0xCBF43926u);
    uint32_t split = rig_crc32(rig_crc32(0, (const uint8_t *)"1234", 4), (const uint8_t *)"56789", 5);
    assert_int_equal(split, 0xCBF43926u);
}

static void round_trip_is_bit_exact_for_any_chunk_size(void **state)
{
    (void)state;
    size_t length = write_file();
    const size_t chunks[] = {1, 2, 7, 24, 191, 192, 193, 1000, FILE_SIZE};
    for (size_t i = 0; i < sizeof chunks / sizeof chunks[0]; i++) {
        rig_td_reader r;
        int samples;
        assert_int_equal(read_all(&r, length, chunks[i], &samples), RIG_TD_COMPLETE);
        assert_int_equal(samples, SAMPLES);
        assert_int_equal(r.header.joint_count, JOINTS);
        assert_int_equal(r.header.period_ns, 1000000);
        assert_true(r.header.accel_limit[2] == 11.8);
        assert_string_equal(r.header.robot_model, "paper-3r");
        assert_string_equal(r.header.planner, "test fixture");
    }
}

static void expect_error(rig_td_result expected, const char *field, uint64_t offset)
{
    rig_td_reader r;
    int samples;
    assert_int_equal(read_all(&r, FILE_SIZE, 13, &samples), expected);
    assert_string_equal(r.error_field, field);
    assert_int_equal(r.error_offset, offset);
    /* Once failed, the reader stays failed. */
    size_t used;
    assert_int_equal(rig_td_reader_feed(&r, file, 1, &used), expected);
    assert_int_equal(used, 0);
    assert_int_equal(rig_td_reader_finish(&r), expected);
}

static void rejects_truncated_file(void **state)
{
    (void)state;
    write_file();
    const size_t cuts[] = {0, 5, 100, RIG_TD_HEADER_SIZE, RIG_TD_HEADER_SIZE + 11, FILE_SIZE - 1};
    for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
        rig_td_reader r;
        int samples;
        assert_int_equal(read_all(&r, cuts[i], 64, &samples), RIG_TD_ERR_TRUNCATED);
        assert_int_equal(r.error_offset, cuts[i]);
    }
}

static void rejects_bad_magic(void **state)
{
    (void)state;
    write_file();
    file[3] = 'X';
    fix_crcs();
    expect_error(RIG_TD_ERR_BAD_MAGIC, "magic", 0);
}

static void rejects_text_mode_mangled_magic(void **state)
{
    (void)state;
    write_file();
    memmove(file + 7, file + 6, 10); /* "\n" became "\r\n" */
    file[6] = '\r';
    expect_error(RIG_TD_ERR_BAD_MAGIC, "magic", 0);
}

static void rejects_unknown_version(void **state)
{
    (void)state;
    write_file();
    put_u16(8, 2);
    fix_crcs();
    expect_error(RIG_TD_ERR_UNKNOWN_VERSION, "format_version", 8);
}

static void rejects_bad_header_size(void **state)
{
    (void)state;
    write_file();
    put_u16(10, 128);
    fix_crcs();
    expect_error(RIG_TD_ERR_BAD_HEADER_SIZE, "header_size", 10);
}

static void rejects_unknown_sample_encoding(void **state)
{
    (void)state;
    write_file();
    put_u16(14, 2);
    fix_crcs();
    expect_error(RIG_TD_ERR_BAD_ENCODING, "sample_encoding", 14);
}

static void rejects_zero_and_absurd_joint_counts(void **state)
{
    (void)state;
    const uint16_t counts[] = {0, RIG_MAX_JOINTS + 1, 0xFFFF};
    for (size_t i = 0; i < 3; i++) {
        write_file();
        put_u16(12, counts[i]);
        fix_crcs();
        expect_error(RIG_TD_ERR_BAD_JOINT_COUNT, "joint_count", 12);
    }
}

static void rejects_zero_and_absurd_sample_counts(void **state)
{
    (void)state;
    const uint32_t counts[] = {0, 1, RIG_TD_MAX_SAMPLES + 1, 0xFFFFFFFFu};
    for (size_t i = 0; i < 4; i++) {
        write_file();
        put_u32(20, counts[i]);
        fix_crcs();
        expect_error(RIG_TD_ERR_BAD_SAMPLE_COUNT, "sample_count", 20);
    }
}

static void rejects_zero_and_absurd_periods(void **state)
{
    (void)state;
    const uint32_t periods[] = {0, RIG_TD_MIN_PERIOD_NS - 1, RIG_TD_MAX_PERIOD_NS + 1};
    for (size_t i = 0; i < 3; i++) {
        write_file();
        put_u32(16, periods[i]);
        fix_crcs();
        expect_error(RIG_TD_ERR_BAD_PERIOD, "period_ns", 16);
    }
}

static void rejects_bad_acceleration_limits(void **state)
{
    (void)state;
    const double limits[] = {0.0, -1.0, NAN, INFINITY};
    for (size_t i = 0; i < 4; i++) {
        write_file();
        put_f64(32 + 8 * 1, limits[i]);
        fix_crcs();
        expect_error(RIG_TD_ERR_BAD_LIMIT, "accel_limit", 40);
    }
    write_file();
    put_f64(32 + 8 * JOINTS, 5.0); /* an unused slot must be zero */
    fix_crcs();
    expect_error(RIG_TD_ERR_BAD_LIMIT, "accel_limit", 32 + 8 * JOINTS);
}

static void rejects_unprintable_or_unpadded_names(void **state)
{
    (void)state;
    write_file();
    file[96 + 2] = 0x07;
    fix_crcs();
    expect_error(RIG_TD_ERR_BAD_NAME, "robot_model", 96);
    write_file();
    file[128 + 20] = 'x'; /* text after the NUL */
    fix_crcs();
    expect_error(RIG_TD_ERR_BAD_NAME, "planner", 128);
}

static void rejects_nonzero_reserved_bytes(void **state)
{
    (void)state;
    write_file();
    file[24] = 1;
    fix_crcs();
    expect_error(RIG_TD_ERR_RESERVED_NONZERO, "reserved", 24);
    write_file();
    file[170] = 1;
    fix_crcs();
    expect_error(RIG_TD_ERR_RESERVED_NONZERO, "reserved", 160);
}

static void rejects_bad_header_crc(void **state)
{
    (void)state;
    write_file();
    file[96] = 'q'; /* still a valid name: only the CRC can tell */
    expect_error(RIG_TD_ERR_HEADER_CRC, "header_crc", 188);
}

static void rejects_non_finite_samples(void **state)
{
    (void)state;
    const double bad[] = {NAN, INFINITY, -INFINITY};
    for (size_t i = 0; i < 3; i++) {
        write_file();
        size_t at = RIG_TD_HEADER_SIZE + (7 * JOINTS + 2) * 8;
        put_f64(at, bad[i]);
        fix_crcs();
        rig_td_reader r;
        int samples;
        assert_int_equal(read_all(&r, FILE_SIZE, 64, &samples), RIG_TD_ERR_NON_FINITE_SAMPLE);
        assert_int_equal(samples, 7);
        assert_int_equal(r.error_sample, 7);
        assert_int_equal(r.error_joint, 2);
        assert_int_equal(r.error_offset, at);
    }
}

static void rejects_bad_payload_crc(void **state)
{
    (void)state;
    write_file();
    file[RIG_TD_HEADER_SIZE + 100] ^= 0x01; /* a mantissa bit: still finite */
    rig_td_reader r;
    int samples;
    rig_td_reader_init(&r);
    size_t used, at = 0;
    rig_td_result res = RIG_TD_NEED_MORE;
    while (at < FILE_SIZE && res >= 0) {
        res = rig_td_reader_feed(&r, file + at, FILE_SIZE - at, &used);
        at += used;
    }
    assert_int_equal(res, RIG_TD_ERR_PAYLOAD_CRC);
    assert_int_equal(r.error_offset, FILE_SIZE - RIG_TD_TRAILER_SIZE);
    (void)samples;
}

static void rejects_trailing_data(void **state)
{
    (void)state;
    write_file();
    rig_td_reader r;
    int samples;
    assert_int_equal(read_all(&r, FILE_SIZE + 3, 4096, &samples), RIG_TD_ERR_TRAILING_DATA);
    assert_int_equal(r.error_offset, FILE_SIZE);
}

static void device_check_refuses_each_mismatch(void **state)
{
    (void)state;
    rig_td_header h = sample_header();
    rig_td_device_expectation device = {.joint_count = JOINTS, .period_ns = 1000000,
                                        .accel_limit = {11.8, 11.8, 11.8},
                                        .robot_model = "paper-3r"};
    uint16_t joint;
    assert_int_equal(rig_td_check_device(&h, &device, &joint), RIG_TD_HEADER);
    device.period_ns = 2000000;
    assert_int_equal(rig_td_check_device(&h, &device, &joint), RIG_TD_ERR_PERIOD_MISMATCH);
    device.period_ns = 1000000;
    device.joint_count = 4;
    assert_int_equal(rig_td_check_device(&h, &device, &joint), RIG_TD_ERR_JOINT_COUNT_MISMATCH);
    device.joint_count = JOINTS;
    device.accel_limit[1] = 10.0;
    assert_int_equal(rig_td_check_device(&h, &device, &joint), RIG_TD_ERR_LIMIT_MISMATCH);
    assert_int_equal(joint, 1);
    device.accel_limit[1] = 11.8;
    device.robot_model = "other-arm";
    assert_int_equal(rig_td_check_device(&h, &device, &joint), RIG_TD_ERR_MODEL_MISMATCH);
    device.robot_model = "";
    assert_int_equal(rig_td_check_device(&h, &device, &joint), RIG_TD_HEADER);
}

static void writer_refuses_bad_use(void **state)
{
    (void)state;
    rig_td_header h = sample_header();
    rig_td_writer w;
    uint8_t buffer[RIG_TD_HEADER_SIZE];
    h.joint_count = 0;
    assert_int_equal(rig_td_writer_begin(&w, &h, buffer), RIG_TD_ERR_BAD_JOINT_COUNT);
    h = sample_header();
    h.sample_count = 2;
    assert_int_equal(rig_td_writer_begin(&w, &h, buffer), RIG_TD_HEADER);
    double nan_sample[JOINTS] = {0.0, NAN, 0.0};
    double good[JOINTS] = {0.0, 0.0, 0.0};
    assert_int_equal(rig_td_writer_sample(&w, nan_sample, buffer), RIG_TD_ERR_NON_FINITE_SAMPLE);
    assert_int_equal(rig_td_writer_sample(&w, good, buffer), RIG_TD_SAMPLE);
    assert_int_equal(rig_td_writer_end(&w, buffer), RIG_TD_ERR_WRITER_STATE);
    assert_int_equal(rig_td_writer_sample(&w, good, buffer), RIG_TD_SAMPLE);
    assert_int_equal(rig_td_writer_sample(&w, good, buffer), RIG_TD_ERR_WRITER_STATE);
    assert_int_equal(rig_td_writer_end(&w, buffer), RIG_TD_COMPLETE);
}

static void every_result_has_its_own_text(void **state)
{
    (void)state;
    for (int a = RIG_TD_ERR_WRITER_STATE; a <= RIG_TD_COMPLETE; a++) {
        for (int b = a + 1; b <= RIG_TD_COMPLETE; b++) {
            assert_string_not_equal(rig_td_result_text((rig_td_result)a),
                                    rig_td_result_text((rig_td_result)b));
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(crc32_matches_the_standard_check_value),
        cmocka_unit_test(round_trip_is_bit_exact_for_any_chunk_size),
        cmocka_unit_test(rejects_truncated_file),
        cmocka_unit_test(rejects_bad_magic),
        cmocka_unit_test(rejects_text_mode_mangled_magic),
        cmocka_unit_test(rejects_unknown_version),
        cmocka_unit_test(rejects_bad_header_size),
        cmocka_unit_test(rejects_unknown_sample_encoding),
        cmocka_unit_test(rejects_zero_and_absurd_joint_counts),
        cmocka_unit_test(rejects_zero_and_absurd_sample_counts),
        cmocka_unit_test(rejects_zero_and_absurd_periods),
        cmocka_unit_test(rejects_bad_acceleration_limits),
        cmocka_unit_test(rejects_unprintable_or_unpadded_names),
        cmocka_unit_test(rejects_nonzero_reserved_bytes),
        cmocka_unit_test(rejects_bad_header_crc),
        cmocka_unit_test(rejects_non_finite_samples),
        cmocka_unit_test(rejects_bad_payload_crc),
        cmocka_unit_test(rejects_trailing_data),
        cmocka_unit_test(device_check_refuses_each_mismatch),
        cmocka_unit_test(writer_refuses_bad_use),
        cmocka_unit_test(every_result_has_its_own_text),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
