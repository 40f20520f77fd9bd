#pragma once
// Taught-data files on the host: read whole or streamed (every byte checked by the firmware's
// own reader before anything else looks at the plan) and written through the firmware's own
// writer.

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

extern "C" {
#include "rig_taught_data.h"
}

namespace rig {

// What the host writes: format version 2, in CRC blocks of this many samples (16 samples of 3
// joints: 384 bytes a block; a device streaming the plan buffers one block).
constexpr std::uint32_t kTaughtDataBlockSamples = 16;

// A header for a new file: version 2, blocks of kTaughtDataBlockSamples, stop_samples 0
// (unknown), everything else zero for the caller to fill in.
rig_td_header new_taught_data_header();

struct TaughtData {
    rig_td_header header = new_taught_data_header();
    std::vector<double> positions; // sample-major: sample k, joint j at k * joints + j
    // Version 3: the event track (header.event_count of them, in order of sample).
    std::vector<rig_td_event> events;

    std::size_t joints() const { return header.joint_count; }
    std::size_t samples() const { return header.sample_count; }
    double at(std::size_t k, std::size_t j) const { return positions[k * joints() + j]; }
    const double *sample(std::size_t k) const { return &positions[k * joints()]; }
};

// Reads and validates a file. On failure returns false and sets error to a sentence naming
// the file, the byte offset, the field and (for samples and blocks) the sample and joint.
bool read_taught_data(const std::string &path, TaughtData &out, std::string &error);

// Streams a file through the firmware's reader in fixed-size chunks, in constant memory:
// on_header once the header is valid, then on_sample(k, positions) for each sample in order
// (in a version 2 file only once its block's CRC has matched). Returns true only if the whole
// file is valid; on false, error says why and where as read_taught_data does. Callbacks may
// have run for the samples before the fault, so a caller that must not act on a bad file
// keeps what it did with them undoable until this returns.
bool scan_taught_data(const std::string &path,
                      const std::function<void(const rig_td_header &)> &on_header,
                      const std::function<void(std::uint32_t, const double *)> &on_sample,
                      std::string &error);
// The same, with on_event(event) for each event of a version 3 file (after the header,
// before the first sample, each once its CRC has matched).
bool scan_taught_data(const std::string &path,
                      const std::function<void(const rig_td_header &)> &on_header,
                      const std::function<void(const rig_td_event &)> &on_event,
                      const std::function<void(std::uint32_t, const double *)> &on_sample,
                      std::string &error);

// Encodes header, events (header.event_count of them) and positions (which must hold
// sample_count x joint_count values) through
// the firmware's writer, in the version header.format_version names. On failure returns false
// with a sentence in error.
bool encode_taught_data(const TaughtData &data, std::vector<uint8_t> &bytes, std::string &error);

// The one encoder: header, events (header.event_count of them) and sample(k) for k <
// sample_count (each joint_count positions) through the firmware's writer, handed to put()
// piece by piece (at most RIG_TD_HEADER_SIZE bytes at a time) as they are made, so a file
// of any length is written in constant memory. False with a sentence in error if the writer
// refuses something, or false as soon as put() returns false (error then left empty).
bool stream_taught_data(const rig_td_header &header, const std::vector<rig_td_event> &events,
                        const std::function<const double *(std::uint32_t)> &sample,
                        const std::function<bool(const uint8_t *, std::size_t)> &put,
                        std::string &error);

// Encodes and writes a file atomically (write_file_atomically).
bool write_taught_data(const std::string &path, const TaughtData &data, std::string &error);

// Writes path atomically: write() fills PATH.partial, which is renamed onto path only if
// write() returned true and every byte reached the file, so a reader of path sees the old
// file or the whole new one, never a part. On failure the .partial is removed, path is left
// as it was, and error says why: what write() put in it (it starts empty), else that the
// .partial could not be written. An empty path, or one that exists and is not a regular
// file (a directory, a device such as /dev/full, a FIFO), is refused, and nothing is written.
bool write_file_atomically(const std::string &path,
                           const std::function<bool(std::ostream &)> &write, std::string &error);

// True if both paths name one existing file (through links and different spellings).
bool same_file(const std::string &a, const std::string &b);

// One sentence for a device mismatch, or "" if the plan fits.
std::string describe_device_mismatch(const rig_td_header &plan,
                                     const rig_td_device_expectation &device);

} // namespace rig
