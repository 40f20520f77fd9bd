#pragma once
// The one sentence every host tool gives for a plan sample the runtime's check refuses
// (firmware/core/rig_sample_check.h), so rig-play, rig-simulate and rig-td say it alike.

#include <cstdint>
#include <string>

extern "C" {
#include "rig_sample_check.h"
}

namespace rig {

// "sample K, joint J: <verdict name>", and for a second difference ": V rad/s^2 against the
// plan's limit L rad/s^2" (with "(the plan does not start at rest)" for samples 0 and 1 and
// "(the plan does not end at rest)" past the last sample), for a position ": V rad, the
// device's range ends at L rad". K is 0-based, J 1-based. sample_count is the plan's.
std::string describe_sample_problem(const rig_sample_problem &problem,
                                    std::uint32_t sample_count);

} // namespace rig
