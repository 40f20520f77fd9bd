// libFuzzer target: the taught-data reader (firmware/taught_data), differential. The same
// bytes are fed three ways: whole, one byte at a time, and in pseudo-random chunks (sizes 0 to
// 300, drawn from a hash of the input, so every mutation is also a new chunking). The reader
// promises the same answer whatever the chunking (rig_taught_data.h): the same header, events
// and samples, bit for bit and in order, and the same verdict, with the same error offset,
// field, sample and joint. A file it accepts whole is written again through the firmware's
// writer and must come out byte for byte as it went in (reader and writer agree on the
// layout). Anything else aborts.

extern "C" {
#include "rig_taught_data.h"
}

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

// What the reader said, in order: one entry per header, event and sample returned, and the
// verdict at the end.
struct Trace {
    std::vector<std::uint8_t> said; // the results, and the bytes of what came with each
    rig_td_header header{};
    std::vector<double> samples;
    std::vector<rig_td_event> events;
    rig_td_result verdict = RIG_TD_NEED_MORE;
    std::uint64_t error_offset = 0;
    std::string error_field;
    std::uint32_t error_sample = 0;
    std::uint16_t error_joint = 0;
};

template <typename T> void append(std::vector<std::uint8_t> &out, const T &value) {
    const auto *p = reinterpret_cast<const std::uint8_t *>(&value);
    out.insert(out.end(), p, p + sizeof value);
}

void fail(const char *what) {
    std::fprintf(stderr, "fuzz_taught_data: %s\n", what);
    std::abort();
}

// Records one result; false once the reader has failed (nothing more will come).
bool record(Trace &t, const rig_td_reader &reader, rig_td_result r) {
    append(t.said, static_cast<int>(r));
    switch (r) {
    case RIG_TD_HEADER:
        t.header = reader.header;
        append(t.said, reader.header.joint_count);
        append(t.said, reader.header.sample_count);
        break;
    case RIG_TD_EVENT:
        t.events.push_back(reader.event);
        append(t.said, reader.event.sample);
        append(t.said, reader.event.output);
        append(t.said, reader.event.on);
        append(t.said, reader.event.value);
        break;
    case RIG_TD_SAMPLE:
        for (std::uint16_t j = 0; j < reader.header.joint_count; j++) {
            t.samples.push_back(reader.sample[j]);
            append(t.said, reader.sample[j]);
        }
        break;
    default:
        break;
    }
    return r >= 0;
}

// Feeds one chunk, taking every result it gives; false once the reader has failed.
bool feed(Trace &t, rig_td_reader &reader, const std::uint8_t *data, std::size_t length) {
    for (;;) {
        std::size_t used = 0;
        rig_td_result r = rig_td_reader_feed(&reader, data, length, &used);
        if (used > length)
            fail("consumed more than it was given");
        data += used;
        length -= used;
        if (r == RIG_TD_NEED_MORE) {
            if (length != 0)
                fail("NEED_MORE with bytes left in the chunk");
            return true;
        }
        if (!record(t, reader, r))
            return false;
        if (r == RIG_TD_COMPLETE && length == 0)
            return true;
    }
}

// chunk(i) gives the size of the i-th piece (0 allowed: an empty read).
template <typename Chunk> Trace read_in_pieces(const std::uint8_t *data, std::size_t size, Chunk chunk) {
    Trace t;
    rig_td_reader reader;
    rig_td_reader_init(&reader);
    bool alive = true;
    for (std::size_t at = 0, i = 0; alive && at < size; i++) {
        std::size_t n = chunk(i);
        if (n > size - at)
            n = size - at;
        alive = feed(t, reader, data + at, n);
        at += n;
    }
    if (alive) {
        // Drain a checked block's samples, then judge the end of the input.
        std::size_t used = 0;
        rig_td_result r;
        while ((r = rig_td_reader_feed(&reader, nullptr, 0, &used)) == RIG_TD_SAMPLE)
            record(t, reader, r);
        t.verdict = rig_td_reader_finish(&reader);
    } else {
        t.verdict = reader.error;
        if (rig_td_reader_finish(&reader) != reader.error)
            fail("finish after an error gave another error");
    }
    t.error_offset = reader.error_offset;
    t.error_field = reader.error_field ? reader.error_field : "";
    t.error_sample = reader.error_sample;
    t.error_joint = reader.error_joint;
    return t;
}

void same(const Trace &a, const Trace &b, const char *how) {
    if (a.said != b.said || a.verdict != b.verdict || a.error_offset != b.error_offset ||
        a.error_field != b.error_field || a.error_sample != b.error_sample ||
        a.error_joint != b.error_joint) {
        std::fprintf(stderr, "whole: %d at %llu (%s); %s: %d at %llu (%s)\n", a.verdict,
                     static_cast<unsigned long long>(a.error_offset), a.error_field.c_str(), how,
                     b.verdict, static_cast<unsigned long long>(b.error_offset),
                     b.error_field.c_str());
        fail("the verdict depends on how the bytes arrive");
    }
}

// A file the reader accepted, written again through the firmware's writer.
std::vector<std::uint8_t> rewrite(const Trace &t) {
    std::vector<std::uint8_t> out(RIG_TD_HEADER_SIZE);
    rig_td_writer w;
    if (rig_td_writer_begin(&w, &t.header, out.data()) != RIG_TD_HEADER)
        fail("the writer refuses a header the reader accepted");
    for (const rig_td_event &e : t.events) {
        std::uint8_t record[RIG_TD_EVENT_SIZE];
        if (rig_td_writer_event(&w, &e, record) != RIG_TD_EVENT)
            fail("the writer refuses an event the reader accepted");
        out.insert(out.end(), record, record + sizeof record);
    }
    const std::size_t joints = t.header.joint_count;
    std::vector<std::uint8_t> piece(RIG_TD_WRITER_SAMPLE_MAX(joints));
    for (std::size_t k = 0; k * joints < t.samples.size(); k++) {
        std::size_t written = 0;
        if (rig_td_writer_sample(&w, &t.samples[k * joints], piece.data(), &written) != RIG_TD_SAMPLE)
            fail("the writer refuses a sample the reader accepted");
        out.insert(out.end(), piece.begin(), piece.begin() + static_cast<std::ptrdiff_t>(written));
    }
    std::uint8_t trailer[RIG_TD_TRAILER_SIZE];
    if (rig_td_writer_end(&w, trailer) != RIG_TD_COMPLETE)
        fail("the writer refuses to end a file the reader accepted");
    out.insert(out.end(), trailer, trailer + sizeof trailer);
    return out;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    const Trace whole = read_in_pieces(data, size, [size](std::size_t) { return size; });
    same(whole, read_in_pieces(data, size, [](std::size_t) { return std::size_t{1}; }), "bytewise");
    std::uint64_t state = 1469598103934665603ull; // FNV-1a of the input seeds the chunking
    for (std::size_t i = 0; i < size; i++)
        state = (state ^ data[i]) * 1099511628211ull;
    same(whole, read_in_pieces(data, size, [&state](std::size_t) {
             state ^= state << 13, state ^= state >> 7, state ^= state << 17;
             return static_cast<std::size_t>(state % 301);
         }),
         "chunked");
    if (whole.verdict == RIG_TD_COMPLETE) {
        if (whole.samples.size() != std::size_t{whole.header.sample_count} * whole.header.joint_count ||
            whole.events.size() != whole.header.event_count)
            fail("a complete file with samples or events missing");
        if (rewrite(whole) != std::vector<std::uint8_t>(data, data + size))
            fail("the writer does not give back the file the reader accepted");
    }
    return 0;
}
