#pragma once
// Taught-data files on the host: read whole (every byte checked by the firmware's own reader
// before anything else looks at the plan) and written through the firmware's own writer.

#include <string>
#include <vector>

extern "C" {
#include "rig_taught_data.h"
}

namespace rig {

struct TaughtData {
    rig_td_header header{};
    std::vector<double> positions; // sample-major: sample k, joint j at k * joints + j

    std::size_t joints() const { return header.joint_count; }
    std::size_t samples() const { return header.sample_count; }
    double at(std::size_t k, std::size_t j) const { return positions[k * joints() + j]; }
    const double *sample(std::size_t k) const { return &positions[k * joints()]; }
};

// Reads and validates a file. On failure returns false and sets error to a sentence naming
// the file, the byte offset, the field and (for samples) the sample and joint.
bool read_taught_data(const std::string &path, TaughtData &out, std::string &error);

// Encodes header and positions (which must hold sample_count x joint_count values) through
// the firmware's writer. On failure returns false with a sentence in error.
bool encode_taught_data(const TaughtData &data, std::vector<uint8_t> &bytes, std::string &error);

// Encodes and writes a file (beside the target, then renamed into place).
bool write_taught_data(const std::string &path, const TaughtData &data, std::string &error);

// One sentence for a device mismatch, or "" if the plan fits.
std::string describe_device_mismatch(const rig_td_header &plan,
                                     const rig_td_device_expectation &device);

} // namespace rig
