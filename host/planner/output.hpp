#pragma once
// Stage 4, output: a Plan rendered as the taught-data file (through the firmware's own
// writer, rig_taught_data.h), a CSV of the samples, and a report as text and as JSON.
// Everything is rendered in memory first; write_outputs writes only when all of it succeeded.

#include "expected.hpp"
#include "plan.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace rig {

Expected<std::vector<std::uint8_t>> taught_data_bytes(const Plan &plan);

// Header t,q1,q2,q3,x,y,z,speed,s: s, rad, m, m/s (speed from the first difference to the
// previous sample), s the path parameter in m. 17 significant digits, so the file
// round-trips every double.
std::string csv_text(const Plan &plan);

std::string report_text(const Plan &plan);
std::string report_json(const Plan &plan);

// Writes dir/plan.rtd, dir/plan.csv, dir/report.txt, dir/report.json (dir must exist).
Expected<bool> write_outputs(const Plan &plan, const std::string &dir);

} // namespace rig
