#pragma once
// The simulation's outputs: the per-tick CSV, and the metrics as text and as JSON.

#include <ostream>
#include <string>

#include "motion_metrics.hpp"

namespace rig {

void write_simulation_csv(std::ostream &out, const SimulationRun &run, const CartesianTrace &trace);
void write_metrics_text(std::ostream &out, const MotionMetrics &m, const std::string &label);
void write_metrics_json(std::ostream &out, const MotionMetrics &m, const std::string &label);

} // namespace rig
