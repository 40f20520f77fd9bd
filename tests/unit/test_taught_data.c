/* The taught-data format: round trip through the writer and the incremental reader, and one
 * distinct refusal for every kind of bad input. Version 2 (the written version) is the
 * default fixture; version 1 files must still read exactly as before. */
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
#define SAMPLE_BYTES (JOINTS * 8)
#define BLOCK 16 /* the fixture's block_samples: blocks of 16, 16, 16 and 2 samples */
#define V1_SIZE (RIG_TD_HEADER_SIZE + SAMPLES * SAMPLE_BYTES + RIG_TD_TRAILER_SIZE)
#define V2_SIZE (V1_SIZE + 4 * RIG_TD_BLOCK_CRC_SIZE)

/* Room for blocks of 1, and for a block repeated in a file of blocks of BLOCK. */
static uint8_t file[V1_SIZE + SAMPLES * RIG_TD_BLOCK_CRC_SIZE + BLOCK * SAMPLE_BYTES + 64];
static size_t file_length;  /* bytes of the file last written into `file` */
static uint16_t file_version;
static uint32_t file_samples;
static uint32_t file_block; /* block_samples of the file last written (version 2) */

static rig_td_header header_for(uint16_t version, uint32_t samples, uint32_t block)
{
    rig_td_header h;
    memset(&h, 0, sizeof h);
    h.format_version = version;
    h.joint_count = JOINTS;
    h.period_ns = 1000000;
    h.sample_count = samples;
    if (version >= 2) {
        h.block_samples = block;
        h.stop_samples = samples / 5;
    }
    for (int j = 0; j < JOINTS; j++) {
        h.accel_limit[j] = 11.8;
    }
    strcpy(h.robot_model, "paper-3r");
    strcpy(h.planner, "test fixture");
    return h;
}

static rig_td_header sample_header(void)
{
    return header_for(RIG_TD_FORMAT_VERSION, SAMPLES, BLOCK);
}

static double sample_value(uint32_t k, int j)
{
    return 0.1 * (j + 1) * sin(0.05 * (double)k) + 1e-13 * (double)k;
}

/* Writes a file through the writer, sample by sample, appending what each call says. */
static size_t write_file_with(uint16_t version, uint32_t samples, uint32_t block)
{
    rig_td_header h = header_for(version, samples, block);
    rig_td_writer w;
    size_t at = 0;
    assert_true(rig_td_file_size(&h) <= sizeof file);
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_HEADER);
    at += RIG_TD_HEADER_SIZE;
    for (uint32_t k = 0; k < samples; k++) {
        double q[JOINTS];
        for (int j = 0; j < JOINTS; j++) q[j] = sample_value(k, j);
        size_t written = 0;
        assert_int_equal(rig_td_writer_sample(&w, q, file + at, &written), RIG_TD_SAMPLE);
        int ends_block = version >= 2 && ((k + 1) % block == 0 || k + 1 == samples);
        assert_int_equal(written, SAMPLE_BYTES + (ends_block ? RIG_TD_BLOCK_CRC_SIZE : 0));
        at += written;
    }
    assert_int_equal(rig_td_writer_end(&w, file + at), RIG_TD_COMPLETE);
    at += RIG_TD_TRAILER_SIZE;
    assert_int_equal(at, rig_td_file_size(&h));
    file_length = at;
    file_version = version;
    file_samples = samples;
    file_block = block;
    return at;
}

static size_t write_file(void)
{
    size_t length = write_file_with(RIG_TD_FORMAT_VERSION, SAMPLES, BLOCK);
    assert_int_equal(length, V2_SIZE);
    return length;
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

static uint32_t get_u32(size_t offset)
{
    return (uint32_t)file[offset] | ((uint32_t)file[offset + 1] << 8) |
           ((uint32_t)file[offset + 2] << 16) | ((uint32_t)file[offset + 3] << 24);
}

static void put_f64(size_t offset, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 8; i++) file[offset + (size_t)i] = (uint8_t)(bits >> (8 * i));
}

/* Where the bytes of sample k start, in the layout of the file last written. */
static size_t sample_offset(uint32_t k)
{
    size_t crcs = file_version >= 2 ? (size_t)(k / file_block) * RIG_TD_BLOCK_CRC_SIZE : 0;
    return RIG_TD_HEADER_SIZE + (size_t)k * SAMPLE_BYTES + crcs;
}

/* Version 2: where the CRC of block b is. */
static size_t block_crc_offset(uint32_t b)
{
    uint32_t end = (b + 1) * file_block < file_samples ? (b + 1) * file_block : file_samples;
    return sample_offset(end - 1) + SAMPLE_BYTES;
}

/* The CRCs as docs/taught-data-format.md gives them, computed here independently of the
 * writer. Version 2: block b's CRC is CRC-32 of b as a u32 little-endian followed by the
 * block's sample bytes. */
static void fix_block_crcs(void)
{
    if (file_version < 2) return;
    for (uint32_t first = 0, b = 0; first < file_samples; first += file_block, b++) {
        size_t at = sample_offset(first);
        size_t crc_at = block_crc_offset(b);
        const uint8_t index[4] = {(uint8_t)b, (uint8_t)(b >> 8), (uint8_t)(b >> 16),
                                  (uint8_t)(b >> 24)};
        put_u32(crc_at, rig_crc32(rig_crc32(0, index, 4), file + at, crc_at - at));
    }
}

/* The trailer is CRC-32 of the header and the sample bytes, in file order. Version 1: all 192
 * header bytes. Version 2: header bytes 0 to 187 (not header_crc), and the block CRCs between
 * the samples are left out. */
static uint32_t trailer_crc(void)
{
    if (file_version < 2) {
        uint32_t crc = rig_crc32(0, file, RIG_TD_HEADER_SIZE);
        return rig_crc32(crc, file + RIG_TD_HEADER_SIZE, (size_t)file_samples * SAMPLE_BYTES);
    }
    uint32_t crc = rig_crc32(0, file, 188);
    for (uint32_t first = 0, b = 0; first < file_samples; first += file_block, b++) {
        size_t at = sample_offset(first);
        crc = rig_crc32(crc, file + at, block_crc_offset(b) - at);
    }
    return crc;
}

static void fix_trailer(void)
{
    put_u32(file_length - RIG_TD_TRAILER_SIZE, trailer_crc());
}

/* After a deliberate change, make every CRC right again so that only the change is wrong. */
static void fix_crcs(void)
{
    put_u32(188, rig_crc32(0, file, 188));
    fix_block_crcs();
    fix_trailer();
}

/* A deterministic generator for chunk sizes (xorshift32). */
static uint32_t next_random(uint32_t *state)
{
    uint32_t x = *state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    *state = x;
    return x;
}

static void check_sample(const rig_td_reader *r, int index)
{
    for (int j = 0; j < JOINTS; j++) {
        assert_true(r->sample[j] == sample_value((uint32_t)index, j));
    }
}

/* Feeds `length` bytes of `file` in chunks of `chunk` (0: random sizes from 0 to 300 drawn
 * from *seed), drains what is pending at the end of the input, and returns the first error or
 * the final result. *samples counts the samples returned, each checked against the fixture. */
static rig_td_result feed_file(rig_td_reader *r, size_t length, size_t chunk, uint32_t *seed,
                               int *samples)
{
    rig_td_reader_init(r);
    size_t at = 0;
    *samples = 0;
    while (at < length) {
        size_t n = chunk != 0 ? chunk : (size_t)(next_random(seed) % 301u);
        if (n > length - at) n = length - at;
        size_t used;
        rig_td_result res = rig_td_reader_feed(r, file + at, n, &used);
        assert_true(used <= n);
        at += used;
        if (res < 0) return res;
        if (res == RIG_TD_SAMPLE) {
            check_sample(r, *samples);
            (*samples)++;
        }
    }
    size_t used;
    rig_td_result res;
    while ((res = rig_td_reader_feed(r, NULL, 0, &used)) == RIG_TD_SAMPLE) {
        assert_int_equal(used, 0);
        check_sample(r, *samples);
        (*samples)++;
    }
    if (res < 0) return res;
    assert_int_equal(rig_td_reader_pending(r), 0);
    return rig_td_reader_finish(r);
}

static rig_td_result read_all(rig_td_reader *r, size_t length, size_t chunk, int *samples)
{
    return feed_file(r, length, chunk, NULL, samples);
}

static void crc32_matches_the_standard_check_value(void **state)
{
    (void)state;
    assert_int_equal(rig_crc32(0, (const uint8_t *)"123456789", 9), 0xCBF43926u);
    uint32_t split = rig_crc32(rig_crc32(0, (const uint8_t *)"1234", 4), (const uint8_t *)"56789", 5);
    assert_int_equal(split, 0xCBF43926u);
}

static void check_fixture_header(const rig_td_reader *r)
{
    assert_int_equal(r->header.joint_count, JOINTS);
    assert_int_equal(r->header.period_ns, 1000000);
    assert_true(r->header.accel_limit[2] == 11.8);
    assert_string_equal(r->header.robot_model, "paper-3r");
    assert_string_equal(r->header.planner, "test fixture");
}

static void round_trip_is_bit_exact_for_any_chunk_size(void **state)
{
    (void)state;
    size_t length = write_file();
    assert_int_equal(file_version, 2);
    const size_t chunks[] = {1, 2, 7, 24, 191, 192, 193, 1000, V2_SIZE};
    for (size_t i = 0; i < sizeof chunks / sizeof chunks[0]; i++) {
        rig_td_reader r;
        int samples;
        assert_int_equal(read_all(&r, length, chunks[i], &samples), RIG_TD_COMPLETE);
        assert_int_equal(samples, SAMPLES);
        check_fixture_header(&r);
        assert_int_equal(r.header.format_version, 2);
        assert_int_equal(r.header.block_samples, BLOCK);
        assert_int_equal(r.header.stop_samples, SAMPLES / 5);
    }
}

static void v2_round_trip_with_random_chunks_and_block_sizes(void **state)
{
    (void)state;
    const uint32_t blocks[] = {1, 2, 7, 16, 25, 31, RIG_TD_MAX_BLOCK_SAMPLES};
    const uint32_t counts[] = {2, 3, 31, 32, 33, SAMPLES};
    uint32_t seed = 0x9E3779B9u;
    for (size_t b = 0; b < sizeof blocks / sizeof blocks[0]; b++) {
        for (size_t c = 0; c < sizeof counts / sizeof counts[0]; c++) {
            size_t length = write_file_with(2, counts[c], blocks[b]);
            for (int trial = 0; trial < 20; trial++) {
                rig_td_reader r;
                int samples;
                assert_int_equal(feed_file(&r, length, 0, &seed, &samples), RIG_TD_COMPLETE);
                assert_int_equal(samples, counts[c]);
                assert_int_equal(r.header.block_samples, blocks[b]);
                assert_int_equal(r.samples_read, counts[c]);
            }
        }
    }
}

/* The drain the header documents: after a block's CRC the other samples of the block come one
 * per call, without input and without taking a byte; then the reader wants more. */
static void pending_samples_drain_with_zero_length_calls(void **state)
{
    (void)state;
    write_file();
    rig_td_reader r;
    rig_td_reader_init(&r);
    size_t used;
    assert_int_equal(rig_td_reader_feed(&r, NULL, 0, &used), RIG_TD_NEED_MORE);
    assert_int_equal(rig_td_reader_feed(&r, file, file_length, &used), RIG_TD_HEADER);
    assert_int_equal(used, RIG_TD_HEADER_SIZE);
    size_t at = used;
    assert_int_equal(rig_td_reader_feed(&r, NULL, 0, &used), RIG_TD_NEED_MORE);
    /* All but the last byte of block 0's CRC: nothing yet. */
    size_t crc0 = block_crc_offset(0);
    assert_int_equal(rig_td_reader_feed(&r, file + at, crc0 + 3 - at, &used), RIG_TD_NEED_MORE);
    assert_int_equal(used, crc0 + 3 - at);
    at += used;
    assert_int_equal(rig_td_reader_pending(&r), 0);
    assert_int_equal(rig_td_reader_feed(&r, file + at, file_length - at, &used), RIG_TD_SAMPLE);
    assert_int_equal(used, 1);
    at += used;
    check_sample(&r, 0);
    assert_int_equal(rig_td_reader_pending(&r), BLOCK - 1);
    for (int k = 1; k < BLOCK; k++) {
        assert_int_equal(rig_td_reader_feed(&r, NULL, 0, &used), RIG_TD_SAMPLE);
        assert_int_equal(used, 0);
        check_sample(&r, k);
        assert_int_equal(rig_td_reader_pending(&r), BLOCK - 1 - k);
    }
    assert_int_equal(rig_td_reader_feed(&r, NULL, 0, &used), RIG_TD_NEED_MORE);
    /* With data offered while samples are pending, the data is left alone. */
    assert_int_equal(rig_td_reader_feed(&r, file + at, file_length - at, &used), RIG_TD_SAMPLE);
    check_sample(&r, BLOCK);
    at += used;
    assert_int_equal(rig_td_reader_feed(&r, file + at, file_length - at, &used), RIG_TD_SAMPLE);
    assert_int_equal(used, 0);
    check_sample(&r, BLOCK + 1);
}

/* The promise of version 2: a damaged byte anywhere in block b is refused with
 * RIG_TD_ERR_BLOCK_CRC before any sample of block b is returned, so exactly b * block_samples
 * samples come out first. Every byte of a small file, several kinds of damage, several ways of
 * chunking. */
static void a_damaged_block_is_refused_before_any_of_its_samples(void **state)
{
    (void)state;
    const uint32_t samples = 10, block = 4; /* blocks of 4, 4 and 2 */
    const uint8_t flips[] = {0x01, 0x80, 0xFF};
    const size_t chunks[] = {1, 5, 64, 100000};
    size_t length = write_file_with(2, samples, block);
    uint8_t good[sizeof file];
    memcpy(good, file, length);
    for (size_t at = 0; at < length; at++) {
        for (size_t f = 0; f < sizeof flips; f++) {
            for (size_t c = 0; c < sizeof chunks / sizeof chunks[0]; c++) {
                memcpy(file, good, length);
                file[at] ^= flips[f];
                rig_td_reader r;
                int returned;
                rig_td_result res = read_all(&r, length, chunks[c], &returned);
                assert_true(res < 0);
                if (at < RIG_TD_HEADER_SIZE) {
                    assert_int_equal(returned, 0);
                } else if (at >= length - RIG_TD_TRAILER_SIZE) {
                    assert_int_equal(res, RIG_TD_ERR_PAYLOAD_CRC);
                    assert_int_equal(returned, samples);
                } else {
                    /* A sample byte or a block-CRC byte of block b. */
                    uint32_t b = 0;
                    while (at >= block_crc_offset(b) + RIG_TD_BLOCK_CRC_SIZE) b++;
                    assert_int_equal(res, RIG_TD_ERR_BLOCK_CRC);
                    assert_int_equal(returned, b * block);
                    assert_int_equal(r.error_sample, b * block);
                    assert_int_equal(r.error_offset, block_crc_offset(b));
                    assert_string_equal(r.error_field, "block_crc");
                }
            }
        }
    }
}

static void version_1_files_still_read(void **state)
{
    (void)state;
    /* Built by hand, field by field, as docs/taught-data-format.md gives version 1. */
    memset(file, 0, sizeof file);
    const uint8_t magic[8] = {0x52, 0x49, 0x47, 0x54, 0x44, 0x1A, 0x0A, 0x00};
    memcpy(file, magic, 8);
    put_u16(8, 1);
    put_u16(10, 192);
    put_u16(12, JOINTS);
    put_u16(14, 1);
    put_u32(16, 1000000);
    put_u32(20, SAMPLES);
    for (int j = 0; j < JOINTS; j++) put_f64(32 + 8 * (size_t)j, 11.8);
    memcpy(file + 96, "paper-3r", 8);
    memcpy(file + 128, "test fixture", 12);
    for (uint32_t k = 0; k < SAMPLES; k++) {
        for (int j = 0; j < JOINTS; j++) {
            put_f64(RIG_TD_HEADER_SIZE + (size_t)k * SAMPLE_BYTES + 8 * (size_t)j,
                    sample_value(k, j));
        }
    }
    file_length = V1_SIZE;
    file_version = 1;
    file_samples = SAMPLES;
    fix_crcs();
    uint8_t by_hand[V1_SIZE];
    memcpy(by_hand, file, V1_SIZE);

    const size_t chunks[] = {1, 7, 24, 193, V1_SIZE};
    for (size_t i = 0; i < sizeof chunks / sizeof chunks[0]; i++) {
        rig_td_reader r;
        int samples;
        assert_int_equal(read_all(&r, V1_SIZE, chunks[i], &samples), RIG_TD_COMPLETE);
        assert_int_equal(samples, SAMPLES);
        check_fixture_header(&r);
        assert_int_equal(r.header.format_version, 1);
        assert_int_equal(r.header.stop_samples, 0);
        assert_int_equal(r.header.block_samples, 0);
    }
    /* Version 1 returns each sample as soon as its bytes are in: nothing is held back. */
    rig_td_reader r;
    rig_td_reader_init(&r);
    size_t used;
    assert_int_equal(rig_td_reader_feed(&r, file, V1_SIZE, &used), RIG_TD_HEADER);
    assert_int_equal(rig_td_reader_feed(&r, file + used, SAMPLE_BYTES, &used), RIG_TD_SAMPLE);
    check_sample(&r, 0);
    assert_int_equal(rig_td_reader_pending(&r), 0);

    /* The writer still writes version 1, byte for byte the same. */
    assert_int_equal(write_file_with(1, SAMPLES, 0), V1_SIZE);
    assert_memory_equal(file, by_hand, V1_SIZE);
}

static void expect_error(rig_td_result expected, const char *field, uint64_t offset)
{
    rig_td_reader r;
    int samples;
    assert_int_equal(read_all(&r, file_length, 13, &samples), expected);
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
    const uint16_t versions[] = {1, 2};
    for (size_t v = 0; v < 2; v++) {
        size_t length = write_file_with(versions[v], SAMPLES, BLOCK);
        const size_t cuts[] = {0, 5, 100, RIG_TD_HEADER_SIZE, RIG_TD_HEADER_SIZE + 11,
                               RIG_TD_HEADER_SIZE + 16 * SAMPLE_BYTES + 2, length - 1,
                               length - RIG_TD_TRAILER_SIZE};
        for (size_t i = 0; i < sizeof cuts / sizeof cuts[0]; i++) {
            rig_td_reader r;
            int samples;
            assert_int_equal(read_all(&r, cuts[i], 64, &samples), RIG_TD_ERR_TRUNCATED);
            assert_int_equal(r.error_offset, cuts[i]);
        }
    }
    /* Version 2 cut just after the last block's CRC: every block was whole and checked, so
     * every sample was returned (drained), and still the file is refused. */
    rig_td_reader r;
    int samples;
    write_file();
    assert_int_equal(read_all(&r, file_length - RIG_TD_TRAILER_SIZE, 64, &samples),
                     RIG_TD_ERR_TRUNCATED);
    assert_int_equal(samples, SAMPLES);
    /* Cut inside block 1: only block 0 came out. */
    assert_int_equal(read_all(&r, sample_offset(20), 64, &samples), RIG_TD_ERR_TRUNCATED);
    assert_int_equal(samples, BLOCK);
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
    /* 3 is the event track (tests/gcode/test_event_track.c). */
    const uint16_t versions[] = {0, 4, 0xFFFF};
    for (size_t i = 0; i < 3; i++) {
        write_file();
        put_u16(8, versions[i]);
        fix_crcs();
        expect_error(RIG_TD_ERR_UNKNOWN_VERSION, "format_version", 8);
    }
    rig_td_header h = sample_header();
    h.format_version = 4;
    rig_td_writer w;
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_ERR_UNKNOWN_VERSION);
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

static void rejects_bad_block_samples(void **state)
{
    (void)state;
    const uint32_t blocks[] = {0, RIG_TD_MAX_BLOCK_SAMPLES + 1, 0xFFFFFFFFu};
    for (size_t i = 0; i < 3; i++) {
        write_file();
        put_u32(28, blocks[i]);
        fix_crcs();
        expect_error(RIG_TD_ERR_BAD_BLOCK_SAMPLES, "block_samples", 28);
        rig_td_header h = sample_header();
        h.block_samples = blocks[i];
        rig_td_writer w;
        assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_ERR_BAD_BLOCK_SAMPLES);
    }
}

static void rejects_stop_samples_beyond_the_plan(void **state)
{
    (void)state;
    write_file();
    put_u32(24, SAMPLES + 1);
    fix_crcs();
    expect_error(RIG_TD_ERR_BAD_STOP_SAMPLES, "stop_samples", 24);
    rig_td_header h = sample_header();
    h.stop_samples = SAMPLES + 1;
    rig_td_writer w;
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_ERR_BAD_STOP_SAMPLES);
    /* 0 (unknown) and sample_count itself are allowed. */
    const uint32_t fine[] = {0, SAMPLES};
    for (size_t i = 0; i < 2; i++) {
        write_file();
        put_u32(24, fine[i]);
        fix_crcs();
        rig_td_reader r;
        int samples;
        assert_int_equal(read_all(&r, file_length, 100, &samples), RIG_TD_COMPLETE);
        assert_int_equal(r.header.stop_samples, fine[i]);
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
    /* Version 1: bytes 24 to 31 are reserved (version 2 gives them to stop_samples and
     * block_samples). */
    const size_t v1_reserved[] = {24, 28, 31};
    for (size_t i = 0; i < 3; i++) {
        write_file_with(1, SAMPLES, 0);
        file[v1_reserved[i]] = 1;
        fix_crcs();
        expect_error(RIG_TD_ERR_RESERVED_NONZERO, "reserved", 24);
    }
    const uint16_t versions[] = {1, 2};
    for (size_t v = 0; v < 2; v++) {
        write_file_with(versions[v], SAMPLES, BLOCK);
        file[170] = 1;
        fix_crcs();
        expect_error(RIG_TD_ERR_RESERVED_NONZERO, "reserved", 160);
    }
    /* The writer keeps them zero in version 1. */
    rig_td_header h = header_for(1, SAMPLES, 0);
    rig_td_writer w;
    h.stop_samples = 3;
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_ERR_RESERVED_NONZERO);
    h.stop_samples = 0;
    h.block_samples = 16;
    assert_int_equal(rig_td_writer_begin(&w, &h, file), RIG_TD_ERR_RESERVED_NONZERO);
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
        /* Version 1: each sample as it arrives, the ones before it returned. */
        write_file_with(1, SAMPLES, 0);
        size_t at = sample_offset(7) + 2 * 8;
        put_f64(at, bad[i]);
        fix_crcs();
        rig_td_reader r;
        int samples;
        assert_int_equal(read_all(&r, file_length, 64, &samples), RIG_TD_ERR_NON_FINITE_SAMPLE);
        assert_int_equal(samples, 7);
        assert_int_equal(r.error_sample, 7);
        assert_int_equal(r.error_joint, 2);
        assert_int_equal(r.error_offset, at);
        assert_string_equal(r.error_field, "sample");

        /* Version 2: each sample of a block whose CRC vouches for it, before any of the block
         * is returned. Sample 20 is in block 1 (16 to 31). */
        write_file();
        at = sample_offset(20) + 1 * 8;
        put_f64(at, bad[i]);
        fix_crcs();
        assert_int_equal(read_all(&r, file_length, 64, &samples), RIG_TD_ERR_NON_FINITE_SAMPLE);
        assert_int_equal(samples, BLOCK);
        assert_int_equal(r.error_sample, 20);
        assert_int_equal(r.error_joint, 1);
        assert_int_equal(r.error_offset, at);
        assert_string_equal(r.error_field, "sample");
    }
}

static void rejects_bad_block_crc(void **state)
{
    (void)state;
    write_file();
    size_t at = block_crc_offset(2);
    put_u32(at, get_u32(at) ^ 0x00010000u);
    fix_trailer(); /* only the block's CRC is wrong */
    rig_td_reader r;
    int samples;
    assert_int_equal(read_all(&r, file_length, 64, &samples), RIG_TD_ERR_BLOCK_CRC);
    assert_int_equal(samples, 2 * BLOCK);
    assert_int_equal(r.error_sample, 2 * BLOCK);
    assert_int_equal(r.error_offset, at);
    assert_string_equal(r.error_field, "block_crc");
    /* The short last block is checked too. */
    write_file();
    at = sample_offset(SAMPLES - 1);
    file[at] ^= 0x01;
    fix_trailer();
    assert_int_equal(read_all(&r, file_length, 64, &samples), RIG_TD_ERR_BLOCK_CRC);
    assert_int_equal(samples, 3 * BLOCK);
    assert_int_equal(r.error_sample, 3 * BLOCK);
    assert_int_equal(r.error_offset, block_crc_offset(3));
}

/* Feeds the file in one piece, as far as the reader takes it, without the drain helper. */
static rig_td_result feed_whole(rig_td_reader *r, int *samples)
{
    rig_td_reader_init(r);
    size_t used, at = 0;
    rig_td_result res = RIG_TD_NEED_MORE;
    *samples = 0;
    while (at < file_length && res >= 0) {
        res = rig_td_reader_feed(r, file + at, file_length - at, &used);
        at += used;
        if (res == RIG_TD_SAMPLE) (*samples)++;
    }
    return res;
}

/* The trailer covers the sample bytes on its own. Version 1: damage to a sample. Version 2:
 * damage to a sample whose block CRC was made to match it again (as a tool that rewrites a
 * block would), which only the trailer can see, after every block has checked. */
static void rejects_bad_payload_crc(void **state)
{
    (void)state;
    const uint16_t versions[] = {1, 2};
    for (size_t v = 0; v < 2; v++) {
        write_file_with(versions[v], SAMPLES, BLOCK);
        file[sample_offset(33) + 3] ^= 0x01; /* a mantissa bit of sample 33: still finite */
        fix_block_crcs();
        rig_td_reader r;
        int samples;
        assert_int_equal(feed_whole(&r, &samples), RIG_TD_ERR_PAYLOAD_CRC);
        assert_int_equal(samples, SAMPLES);
        assert_int_equal(r.error_offset, file_length - RIG_TD_TRAILER_SIZE);
        assert_string_equal(r.error_field, "crc32");
    }
}

/* Every bit of the trailer matters, in both versions, and the samples before it are whole. */
static void a_damaged_trailer_is_refused(void **state)
{
    (void)state;
    const uint16_t versions[] = {1, 2};
    for (size_t v = 0; v < 2; v++) {
        write_file_with(versions[v], SAMPLES, BLOCK);
        size_t at = file_length - RIG_TD_TRAILER_SIZE;
        assert_int_equal(get_u32(at), trailer_crc()); /* the writer's is the documented one */
        for (int bit = 0; bit < 32; bit++) {
            put_u32(at, trailer_crc() ^ (1u << bit));
            rig_td_reader r;
            int samples;
            assert_int_equal(read_all(&r, file_length, 100, &samples), RIG_TD_ERR_PAYLOAD_CRC);
            assert_int_equal(samples, SAMPLES);
            assert_int_equal(r.error_offset, at);
            assert_string_equal(r.error_field, "crc32");
        }
    }
}

/* Another valid header put in front of a plan's samples: same joint count, sample count and
 * block size (so every block CRC still matches), other contents, its own header CRC correct.
 * Version 2's trailer leaves out header_crc, so it covers what the header says and refuses the
 * file at the trailer, after every sample has come out. Version 1 reads exactly as before: its
 * trailer runs through header_crc into the CRC's residue, and the same swap passes. */
static void a_v2_header_swapped_for_another_is_refused_at_the_trailer(void **state)
{
    (void)state;
    const size_t chunks[] = {1, 13, 192, 100000};
    for (int variant = 0; variant < 6; variant++) {
        const uint16_t versions[] = {1, 2};
        for (size_t v = 0; v < 2; v++) {
            uint32_t block = versions[v] >= 2 ? BLOCK : 0;
            rig_td_header other = header_for(versions[v], SAMPLES, block);
            switch (variant) {
            case 0: strcpy(other.planner, "rig-plan/other"); break;
            case 1: other.accel_limit[1] = 20.0; break;
            case 2: strcpy(other.robot_model, "other-3r"); break;
            case 3: other.period_ns = 2000000; break;
            case 4: other.stop_samples = versions[v] >= 2 ? SAMPLES : 0; break;
            default: /* the same header: nothing to catch */ break;
            }
            uint8_t replacement[RIG_TD_HEADER_SIZE];
            rig_td_writer w;
            assert_int_equal(rig_td_writer_begin(&w, &other, replacement), RIG_TD_HEADER);
            size_t length = write_file_with(versions[v], SAMPLES, block);
            int same = memcmp(file, replacement, RIG_TD_HEADER_SIZE) == 0;
            assert_int_equal(same, variant == 4 ? versions[v] < 2 : variant == 5);
            memcpy(file, replacement, RIG_TD_HEADER_SIZE); /* header CRC right, trailer kept */
            int caught = versions[v] >= 2 && !same;
            for (size_t c = 0; c < sizeof chunks / sizeof chunks[0]; c++) {
                rig_td_reader r;
                int samples;
                rig_td_result res = read_all(&r, length, chunks[c], &samples);
                assert_int_equal(samples, SAMPLES); /* every header and block check passed */
                if (caught) {
                    assert_int_equal(res, RIG_TD_ERR_PAYLOAD_CRC);
                    assert_int_equal(r.error_offset, length - RIG_TD_TRAILER_SIZE);
                    assert_string_equal(r.error_field, "crc32");
                } else {
                    assert_int_equal(res, RIG_TD_COMPLETE);
                }
            }
        }
    }
    /* Version 2's trailer is not version 1's rule (the whole header) applied to the file. */
    write_file();
    uint32_t whole_header = rig_crc32(0, file, RIG_TD_HEADER_SIZE);
    for (uint32_t first = 0, b = 0; first < SAMPLES; first += BLOCK, b++) {
        whole_header = rig_crc32(whole_header, file + sample_offset(first),
                                 block_crc_offset(b) - sample_offset(first));
    }
    assert_int_not_equal(get_u32(file_length - RIG_TD_TRAILER_SIZE), whole_header);
}

/* The writer's CRCs are the ones the format defines: recomputing every CRC by hand from
 * docs/taught-data-format.md changes no byte, for several block sizes. No block's CRC is the
 * CRC of its samples alone: its index is in it (block 0's too). */
static void v2_crcs_are_the_documented_ones(void **state)
{
    (void)state;
    const uint32_t blocks[] = {1, 7, BLOCK, RIG_TD_MAX_BLOCK_SAMPLES};
    for (size_t i = 0; i < sizeof blocks / sizeof blocks[0]; i++) {
        size_t length = write_file_with(2, SAMPLES, blocks[i]);
        uint8_t written[sizeof file];
        memcpy(written, file, length);
        fix_crcs();
        assert_memory_equal(file, written, length);
        for (uint32_t b = 0; b * blocks[i] < SAMPLES; b++) {
            size_t at = sample_offset(b * blocks[i]);
            size_t crc_at = block_crc_offset(b);
            assert_int_not_equal(get_u32(crc_at), rig_crc32(0, file + at, crc_at - at));
        }
    }
}

/* The bytes of block b (its samples and its CRC) in the fixture of blocks of BLOCK. */
static size_t block_start(uint32_t b) { return sample_offset(b * BLOCK); }
static size_t block_end(uint32_t b) { return block_crc_offset(b) + RIG_TD_BLOCK_CRC_SIZE; }

/* Reads the rearranged file in several chunkings and checks that it is refused at block b,
 * with exactly the samples before block b returned (each checked against the original by
 * feed_file, so none of a misplaced block came out). */
static void expect_refused_at_block(size_t length, uint32_t b)
{
    const size_t chunks[] = {1, 13, 388, 100000};
    for (size_t c = 0; c < sizeof chunks / sizeof chunks[0]; c++) {
        rig_td_reader r;
        int samples;
        assert_int_equal(read_all(&r, length, chunks[c], &samples), RIG_TD_ERR_BLOCK_CRC);
        assert_int_equal(samples, b * BLOCK);
        assert_int_equal(r.samples_read, b * BLOCK);
        assert_int_equal(r.error_sample, b * BLOCK);
        assert_int_equal(r.error_offset, block_crc_offset(b));
        assert_string_equal(r.error_field, "block_crc");
    }
}

/* Two whole blocks of the same length, each with its own (correct) CRC, swapped: the first of
 * them is refused, before any of its samples is returned. The trailer is made to match the
 * swapped order, so only the blocks' numbering can tell. */
static void swapped_blocks_are_refused(void **state)
{
    (void)state;
    const uint32_t pairs[][2] = {{1, 2}, {0, 1}, {0, 2}};
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
        uint32_t a = pairs[i][0], b = pairs[i][1];
        size_t length = write_file();
        size_t size = block_end(a) - block_start(a);
        assert_int_equal(size, block_end(b) - block_start(b));
        uint8_t saved[BLOCK * SAMPLE_BYTES + RIG_TD_BLOCK_CRC_SIZE];
        memcpy(saved, file + block_start(a), size);
        memcpy(file + block_start(a), file + block_start(b), size);
        memcpy(file + block_start(b), saved, size);
        fix_trailer();
        expect_refused_at_block(length, a);
    }
}

/* A block repeated, with its CRC: in place of the next block, and inserted after itself (the
 * file one block longer). Refused where the copy stands. */
static void a_repeated_block_is_refused(void **state)
{
    (void)state;
    size_t length = write_file();
    size_t size = block_end(1) - block_start(1);
    memcpy(file + block_start(2), file + block_start(1), size);
    fix_trailer();
    expect_refused_at_block(length, 2);

    length = write_file();
    memmove(file + block_end(1) + size, file + block_end(1), length - block_end(1));
    memcpy(file + block_end(1), file + block_start(1), size);
    length += size;
    expect_refused_at_block(length, 2);
}

/* A whole block (samples and CRC) dropped: the next block arrives in its place and is refused
 * there. */
static void a_dropped_block_is_refused(void **state)
{
    (void)state;
    const uint32_t dropped[] = {0, 1};
    for (size_t i = 0; i < sizeof dropped / sizeof dropped[0]; i++) {
        uint32_t b = dropped[i];
        size_t length = write_file();
        size_t size = block_end(b) - block_start(b);
        memmove(file + block_start(b), file + block_end(b), length - block_end(b));
        expect_refused_at_block(length - size, b);
    }
    /* Block 2 dropped: what follows (the short block 3 and the trailer) is too short to be
     * block 2, so the file ends early, after blocks 0 and 1. */
    size_t length = write_file();
    size_t size = block_end(2) - block_start(2);
    memmove(file + block_start(2), file + block_end(2), length - block_end(2));
    rig_td_reader r;
    int samples;
    assert_int_equal(read_all(&r, length - size, 64, &samples), RIG_TD_ERR_TRUNCATED);
    assert_int_equal(samples, 2 * BLOCK);
}

static void rejects_trailing_data(void **state)
{
    (void)state;
    write_file();
    rig_td_reader r;
    int samples;
    assert_int_equal(read_all(&r, file_length + 3, 4096, &samples), RIG_TD_ERR_TRAILING_DATA);
    assert_int_equal(r.error_offset, file_length);
}

static void file_size_arithmetic(void **state)
{
    (void)state;
    rig_td_header h = header_for(1, SAMPLES, 0);
    assert_int_equal(rig_td_block_count(&h), 0);
    assert_int_equal(rig_td_file_size(&h), 192 + SAMPLES * 24 + 4);
    h = header_for(2, SAMPLES, BLOCK);
    assert_int_equal(rig_td_block_count(&h), 4); /* 16 + 16 + 16 + 2 */
    assert_int_equal(rig_td_file_size(&h), 192 + SAMPLES * 24 + 4 * 4 + 4);
    h = header_for(2, 32, 16); /* whole blocks only */
    assert_int_equal(rig_td_block_count(&h), 2);
    assert_int_equal(rig_td_file_size(&h), 192 + 32 * 24 + 2 * 4 + 4);
    h = header_for(2, 2, 32); /* one short block */
    assert_int_equal(rig_td_block_count(&h), 1);
    assert_int_equal(rig_td_file_size(&h), 192 + 2 * 24 + 4 + 4);
    /* The largest file: 8 joints, every sample its own block; no 32-bit overflow. */
    h = header_for(2, RIG_TD_MAX_SAMPLES, 1);
    h.joint_count = RIG_TD_JOINT_SLOTS;
    assert_int_equal(rig_td_block_count(&h), RIG_TD_MAX_SAMPLES);
    assert_true(rig_td_file_size(&h) ==
                192u + (uint64_t)RIG_TD_MAX_SAMPLES * (8u * 8u + 4u) + 4u);
    h.block_samples = RIG_TD_MAX_BLOCK_SAMPLES;
    assert_int_equal(rig_td_block_count(&h), RIG_TD_MAX_SAMPLES / RIG_TD_MAX_BLOCK_SAMPLES);
    /* The header is 192 bytes in both versions; the new fields fill the old reserved 8. */
    assert_int_equal(RIG_TD_HEADER_SIZE, 192);
    write_file();
    assert_int_equal(get_u32(24), SAMPLES / 5);
    assert_int_equal(get_u32(28), BLOCK);
    assert_int_equal(file[8], 2);
    /* The reader's block buffer: 32 samples x the build's joints x 8 bytes (2 KB on the host,
     * with 8), and no more. */
    rig_td_reader r;
    assert_int_equal(sizeof r.block, RIG_TD_MAX_BLOCK_SAMPLES * RIG_MAX_JOINTS * 8u);
    assert_int_equal(RIG_TD_WRITER_SAMPLE_MAX(JOINTS), SAMPLE_BYTES + 4);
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
    size_t written = 99;
    h.joint_count = 0;
    assert_int_equal(rig_td_writer_begin(&w, &h, buffer), RIG_TD_ERR_BAD_JOINT_COUNT);
    double good[JOINTS] = {0.0, 0.0, 0.0};
    assert_int_equal(rig_td_writer_sample(&w, good, buffer, &written), RIG_TD_ERR_WRITER_STATE);
    assert_int_equal(written, 0);
    h = sample_header();
    h.sample_count = 2;
    h.stop_samples = 1;
    assert_int_equal(rig_td_writer_begin(&w, &h, buffer), RIG_TD_HEADER);
    double nan_sample[JOINTS] = {0.0, NAN, 0.0};
    assert_int_equal(rig_td_writer_sample(&w, nan_sample, buffer, &written),
                     RIG_TD_ERR_NON_FINITE_SAMPLE);
    assert_int_equal(written, 0);
    assert_int_equal(rig_td_writer_sample(&w, good, buffer, &written), RIG_TD_SAMPLE);
    assert_int_equal(written, SAMPLE_BYTES);
    assert_int_equal(rig_td_writer_end(&w, buffer), RIG_TD_ERR_WRITER_STATE);
    /* The last sample ends the (short) block: its CRC comes with it. */
    assert_int_equal(rig_td_writer_sample(&w, good, buffer, &written), RIG_TD_SAMPLE);
    assert_int_equal(written, SAMPLE_BYTES + RIG_TD_BLOCK_CRC_SIZE);
    assert_int_equal(rig_td_writer_sample(&w, good, buffer, &written), RIG_TD_ERR_WRITER_STATE);
    assert_int_equal(written, 0);
    assert_int_equal(rig_td_writer_end(&w, buffer), RIG_TD_COMPLETE);
}

static void every_result_has_its_own_text(void **state)
{
    (void)state;
    for (int a = RIG_TD_ERR_BLOCK_CRC; a <= RIG_TD_COMPLETE; a++) {
        assert_string_not_equal(rig_td_result_text((rig_td_result)a), "unknown result");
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
        cmocka_unit_test(v2_round_trip_with_random_chunks_and_block_sizes),
        cmocka_unit_test(pending_samples_drain_with_zero_length_calls),
        cmocka_unit_test(a_damaged_block_is_refused_before_any_of_its_samples),
        cmocka_unit_test(version_1_files_still_read),
        cmocka_unit_test(rejects_truncated_file),
        cmocka_unit_test(rejects_bad_magic),
        cmocka_unit_test(rejects_text_mode_mangled_magic),
        cmocka_unit_test(rejects_unknown_version),
        cmocka_unit_test(rejects_bad_header_size),
        cmocka_unit_test(rejects_unknown_sample_encoding),
        cmocka_unit_test(rejects_zero_and_absurd_joint_counts),
        cmocka_unit_test(rejects_zero_and_absurd_sample_counts),
        cmocka_unit_test(rejects_zero_and_absurd_periods),
        cmocka_unit_test(rejects_bad_block_samples),
        cmocka_unit_test(rejects_stop_samples_beyond_the_plan),
        cmocka_unit_test(rejects_bad_acceleration_limits),
        cmocka_unit_test(rejects_unprintable_or_unpadded_names),
        cmocka_unit_test(rejects_nonzero_reserved_bytes),
        cmocka_unit_test(rejects_bad_header_crc),
        cmocka_unit_test(rejects_non_finite_samples),
        cmocka_unit_test(rejects_bad_block_crc),
        cmocka_unit_test(rejects_bad_payload_crc),
        cmocka_unit_test(a_damaged_trailer_is_refused),
        cmocka_unit_test(a_v2_header_swapped_for_another_is_refused_at_the_trailer),
        cmocka_unit_test(v2_crcs_are_the_documented_ones),
        cmocka_unit_test(swapped_blocks_are_refused),
        cmocka_unit_test(a_repeated_block_is_refused),
        cmocka_unit_test(a_dropped_block_is_refused),
        cmocka_unit_test(rejects_trailing_data),
        cmocka_unit_test(file_size_arithmetic),
        cmocka_unit_test(device_check_refuses_each_mismatch),
        cmocka_unit_test(writer_refuses_bad_use),
        cmocka_unit_test(every_result_has_its_own_text),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
