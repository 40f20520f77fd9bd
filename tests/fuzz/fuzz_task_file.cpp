// libFuzzer target: the task file front end through planning. Any bytes are read as a task
// file (host/planner task_file, task_check); a task that reads is planned by both methods
// while it is small (plan_bound.hpp). Every input must end as a plan or as a refusal whose
// text names the file (the planner's stages name themselves: "sampling: ..."), never as a crash, an exception, a hang or a sanitizer report; a plan
// the paper's method returns must keep its sampled joint accelerations within the limits it
// claims (plan.hpp: "a plan that cannot be brought within the limits is an error").

#include "plan.hpp"
#include "plan_bound.hpp"
#include "task_check.hpp"
#include "task_file.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

const char *const name = "fuzz.toml";

void refused_well(const rig::Error &error) {
    if (error.text().rfind(name, 0) != 0) {
        std::fprintf(stderr, "a refusal that does not name the file: %s\n", error.text().c_str());
        std::abort();
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    auto read = rig::parse_task(std::string(reinterpret_cast<const char *>(data), size), name);
    if (!read) {
        refused_well(read.error());
        return 0;
    }
    if (!read->gcode_program.empty())
        return 0; // [path] gcode names a program file: fuzz_gcode reads programs
    auto task = rig::check_task(std::move(read.value()));
    if (!task) {
        refused_well(task.error());
        return 0;
    }
    if (!rig::fuzz::small_enough_to_plan(task.value()))
        return 0;
    auto paper = rig::plan_paper(task.value(), rig::fuzz::bounded_options());
    if (!paper && paper.error().text().empty())
        std::abort();
    if (paper && !paper->measures.meets_limits()) {
        std::fprintf(stderr, "plan_paper returned a plan that breaks its limits\n");
        std::abort();
    }
    (void)rig::plan_conventional(task.value());
    return 0;
}
