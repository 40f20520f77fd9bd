// The defaults people expect and the planner's bounds (issue 12): corner.fit = "shrink" by
// default, every shrunk corner named in the report; a plan of more samples than
// --max-samples or the taught-data format holds is refused before any sample is made.

#include "plan.hpp"
#include "sampling.hpp"

#include <initializer_list>
#include "test_support.hpp" // last: see there

using rig_test::edit;
using rig_test::paper_task_toml;
using rig_test::task_from;

namespace {

void expect_parts(const std::string &message, std::initializer_list<const char *> parts) {
    std::printf("%s\n", message.c_str());
    for (const char *part : parts)
        if (message.find(part) == std::string::npos) {
            std::fprintf(stderr, "message lacks \"%s\"\n", part);
            fail();
        }
}

// A second corner 13 mm after the first: too close for the tube rule's 7.5 mm tangents.
std::string crowded_task(const std::string &fit_line) {
    return edit(edit(paper_task_toml(), "[[0.41, 0.10, 0.15], [0.28, -0.10, 0.30]]",
                     "[[0.41, 0.10, 0.15], [0.405, 0.11, 0.16]]"),
                "rule = \"tube\"", "rule = \"tube\"\n" + fit_line);
}

void shrink_is_the_default_and_the_report_names_the_corner(void **) {
    const rig::Task task = task_from(crowded_task(""));
    assert_int_equal(static_cast<int>(task.corner_fit), static_cast<int>(rig::CornerFit::shrink));
    auto plan = rig::plan_paper(task);
    assert_true(static_cast<bool>(plan));
    assert_true(plan->path.corners[0].shrunk);
    assert_true(plan->path.corners[0].radius < plan->path.corners[0].rule_radius);
    assert_true(plan->measures.meets_limits() && plan->within_allowance());
    const std::string line = rig::shrunk_corners_line(plan.value(), 5);
    expect_parts(line, {"corner(s) shrunk", "path.corners[0] (r "});
    assert_true(rig::report_text(plan.value()).find(line) != std::string::npos);
    // The paper task itself has room for its corners: nothing to report.
    auto roomy = rig::plan_paper(task_from(paper_task_toml()));
    assert_true(static_cast<bool>(roomy));
    assert_true(rig::shrunk_corners_line(roomy.value(), 5).empty());
}

void refuse_stays_available(void **) {
    const rig::Task task = task_from(crowded_task("fit = \"refuse\""));
    auto path = rig::build_path(task);
    assert_false(static_cast<bool>(path));
    expect_parts(path.error().text(), {"segment too short for its corners"});
}

// The paper task needs 1559 samples at 1 ms: --max-samples 1000 refuses it, naming both.
void more_samples_than_asked_is_refused_before_sampling(void **) {
    rig::PaperOptions options;
    options.max_samples = 1000;
    auto plan = rig::plan_paper(task_from(paper_task_toml()), options);
    assert_false(static_cast<bool>(plan));
    expect_parts(plan.error().text(), {"sampling", "would need 1559", "--max-samples 1000"});
    options.max_samples = 2000; // within it: planned
    assert_true(static_cast<bool>(rig::plan_paper(task_from(paper_task_toml()), options)));
}

// v_a = 1e-6 m/s: about 5e5 s of motion, 5e8 samples at 1 ms, beyond the format's 2^26. It
// used to die of std::bad_alloc; it is refused before a sample is made.
void more_samples_than_the_format_holds_is_refused(void **) {
    const rig::Task task =
        task_from(edit(paper_task_toml(), "assigned_velocity = 0.4", "assigned_velocity = 1e-6"));
    auto plan = rig::plan_paper(task);
    assert_false(static_cast<bool>(plan));
    expect_parts(plan.error().text(), {"would need", "taught-data format's cap of 67108864"});
    auto conventional = rig::plan_conventional(task);
    assert_false(static_cast<bool>(conventional));
    expect_parts(conventional.error().text(), {"taught-data format's cap of 67108864"});
}

// Between samples the joint-space chord goes further from the path than the samples, the more
// the coarser the period (t_s^2): the corners are planned within rho less its bound, so the
// chords stay within rho, and a period whose bound leaves no room is refused, naming both.
void chord_deviation_is_planned_within_the_allowance(void **) {
    const auto at = [](const std::string &period) {
        return task_from(edit(paper_task_toml(), "sample_period = 0.001", "sample_period = " + period));
    };
    for (const char *period : {"0.001", "0.01", "0.03", "0.04"}) {
        const rig::Task task = at(period);
        const double bound = rig::chord_deviation_bound(task);
        auto plan = rig::plan_paper(task);
        assert_true(static_cast<bool>(plan));
        const rig::Measures &m = plan->measures;
        std::printf("t_s %s s: bound %.4g mm (%.4f rho); samples %.6f rho, chords %.6f rho\n",
                    period, bound * 1e3, bound / task.allowance, m.deviation_ratio,
                    m.chord_deviation_ratio);
        assert_true(m.deviation_ratio <= 1.0 - bound / task.allowance);
        assert_true(m.chord_deviation_ratio <= 1.0);
        // At a coarse period the bound is needed: the chords go beyond what the corners were
        // given (at 1 ms they stay inside it).
        if (task.sample_period >= 0.03)
            assert_true(m.max_chord_deviation > task.allowance - bound);
    }
    for (const char *period : {"0.05", "0.1"}) {
        auto parsed = rig::parse_task(edit(paper_task_toml(), "sample_period = 0.001",
                                           std::string("sample_period = ") + period),
                                      "test.toml");
        assert_true(static_cast<bool>(parsed));
        auto checked = rig::check_task(parsed.value());
        assert_false(static_cast<bool>(checked));
        char bound[32];
        std::snprintf(bound, sizeof bound, "%.6g mm", rig::chord_deviation_bound(parsed.value()) * 1e3);
        expect_parts(checked.error().text(),
                     {"test.toml:", "motion.sample_period", (std::string(period) + " s").c_str(),
                      "allowance of 4 mm", bound});
    }
}

void sample_count_matches_the_sampler(void **) {
    const rig::Task task = task_from(paper_task_toml());
    auto plan = rig::plan_paper(task);
    assert_true(static_cast<bool>(plan));
    assert_true(rig::sample_count(plan->law.duration, task.sample_period) ==
                static_cast<double>(plan->sample_count));
}

} // namespace

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(shrink_is_the_default_and_the_report_names_the_corner),
        cmocka_unit_test(refuse_stays_available),
        cmocka_unit_test(more_samples_than_asked_is_refused_before_sampling),
        cmocka_unit_test(more_samples_than_the_format_holds_is_refused),
        cmocka_unit_test(sample_count_matches_the_sampler),
        cmocka_unit_test(chord_deviation_is_planned_within_the_allowance),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
