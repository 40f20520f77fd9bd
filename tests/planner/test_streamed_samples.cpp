// The samples are never held (issue 12 item 5): rig-plan makes them once to measure them and
// again to write them. These tests hold it to writing exactly what it measured: the digest
// taken while measuring equals the digest of what the files hold, read back through the
// readers; and a writer whose samples differ from those measured puts no file in place.

#include "output.hpp"
#include "plan.hpp"
#include "taught_data_file.hpp" // host/common: read_taught_data

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include "test_support.hpp" // last: see there

namespace {

std::string with_servo(const std::string &toml) {
    return toml + "[servo]\nmu1 = -60.0\nmu2 = -60.0\n";
}

// plan.rtd's joints and plan.csv's x, y, z and s, taken sample by sample into the digest the
// planner took of its samples while measuring them.
std::uint64_t digest_of_files(const std::string &dir, std::size_t &samples) {
    rig::TaughtData data;
    std::string error;
    if (!rig::read_taught_data(dir + "/plan.rtd", data, error)) {
        std::fprintf(stderr, "%s\n", error.c_str());
        fail();
    }
    std::ifstream csv(dir + "/plan.csv");
    std::string line;
    std::getline(csv, line); // the header
    rig::SampleDigest digest;
    samples = 0;
    for (std::size_t k = 0; std::getline(csv, line); ++k) {
        // t,q1,q2,q3,x,y,z,speed,s
        double field[9];
        const char *at = line.c_str();
        for (double &f : field) {
            char *end = nullptr;
            f = std::strtod(at, &end);
            assert_true(end != at);
            at = *end == ',' ? end + 1 : end;
        }
        rig::Sample x;
        x.q = {data.at(k, 0), data.at(k, 1), data.at(k, 2)};
        for (int j = 0; j < 3; ++j)
            assert_true(field[1 + j] == x.q[j]); // the CSV's joints are the taught data's
        x.p = {field[4], field[5], field[6]};
        x.s = field[8];
        digest.add(x);
        ++samples;
    }
    assert_int_equal(samples, data.samples());
    return digest.value;
}

void check_written_is_measured(const rig::Plan &plan, const char *name) {
    const std::string dir = std::string("test_streamed_samples_") + name;
    std::filesystem::create_directories(dir);
    auto written = rig::write_outputs(plan, dir);
    if (!written) {
        std::fprintf(stderr, "%s: %s\n", name, written.error().text().c_str());
        fail();
    }
    std::size_t samples = 0;
    const std::uint64_t files = digest_of_files(dir, samples);
    std::printf("%s: %zu samples, digest measured %016llx, of the files %016llx\n", name, samples,
                static_cast<unsigned long long>(plan.sample_digest),
                static_cast<unsigned long long>(files));
    assert_int_equal(samples, plan.sample_count);
    assert_true(files == plan.sample_digest);
}

void written_samples_are_the_measured_ones(void **) {
    auto paper = rig::plan_paper(rig_test::task_from(rig_test::paper_task_toml()));
    assert_true(paper.ok());
    check_written_is_measured(paper.value(), "paper");
    // With [servo], several rounds of planning: the plan written is the last one measured.
    auto servo = rig::plan_paper(rig_test::task_from(with_servo(rig_test::paper_task_toml())));
    assert_true(servo.ok());
    assert_true(servo->servo_rounds >= 1);
    check_written_is_measured(servo.value(), "servo");
    auto conventional =
        rig::plan_conventional(rig_test::task_from(rig_test::paper_task_toml()));
    assert_true(conventional.ok());
    check_written_is_measured(conventional.value(), "conventional");
}

// The check itself: a plan whose samples are not the ones measured (its digest changed, as
// a sample generator that was not deterministic would) writes nothing and names why.
void samples_that_differ_are_not_written(void **) {
    auto plan = rig::plan_paper(rig_test::task_from(rig_test::paper_task_toml()));
    assert_true(plan.ok());
    plan->sample_digest ^= 1;
    const std::string dir = "test_streamed_samples_differ";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    auto written = rig::write_outputs(plan.value(), dir);
    assert_false(written.ok());
    std::printf("refused: %s\n", written.error().text().c_str());
    assert_true(written.error().text().find("differ from the samples measured") != std::string::npos);
    assert_false(std::filesystem::exists(dir + "/plan.rtd"));
    assert_false(std::filesystem::exists(dir + "/plan.rtd.partial"));
    std::ostringstream csv;
    assert_false(rig::write_csv(plan.value(), csv));
}

} // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(written_samples_are_the_measured_ones),
        cmocka_unit_test(samples_that_differ_are_not_written),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
