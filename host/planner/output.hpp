#pragma once
// Stage 4, output: a Plan rendered as the taught-data file (through the firmware's own
// writer, rig_taught_data.h), a CSV of the samples, and a report as text and as JSON.
// write_outputs refuses before writing anything when the taught data cannot be encoded; each
// file is written atomically (FILE.partial, then renamed), the CSV streamed line by line.

#include "expected.hpp"
#include "plan.hpp"

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace rig {

// The taught data whole, in memory (for tests and tools that want the bytes) ...
Expected<std::vector<std::uint8_t>> taught_data_bytes(const Plan &plan);
// ... or streamed into `out` as it is encoded, in constant memory beyond the plan; false with
// error set if the format refuses the plan or `out` fails.
bool write_taught_data(const Plan &plan, std::ostream &out, std::string &error);
// Whether the format will take the plan (its header, and every sample finite), so that
// write_outputs can refuse before it writes anything.
Expected<bool> check_taught_data(const Plan &plan);

// Header t,q1,q2,q3,x,y,z,speed,s: s, rad, m, m/s (speed from the first difference to the
// previous sample), s the path parameter in m. Each number the shortest text that reads back
// as the same double (std::to_chars). write_csv streams it line by line; false if `out` fails.
bool write_csv(const Plan &plan, std::ostream &out);
std::string csv_text(const Plan &plan);

std::string report_text(const Plan &plan);
// The corners corner.fit = "shrink" narrowed to fit half their segments: "" when none, else
// one line naming the first `at_most` of them (their waypoint names) and how many in all.
std::string shrunk_corners_line(const Plan &plan, std::size_t at_most);
std::string report_json(const Plan &plan);

// Writes dir/plan.rtd, dir/plan.csv, dir/report.txt, dir/report.json (dir must exist).
// A file that fails to write leaves the one it would replace as it was.
Expected<bool> write_outputs(const Plan &plan, const std::string &dir);

} // namespace rig
