// What CAM post-processors write (review 8b, notes/review8-gcode.md): G91 moves finer than a
// waypoint keep their increments, and the closing '%' ends the program.

#include "gcode_support.hpp" // last: see there

namespace {

using rig::Vec3;

Vec3 mm(double x, double y, double z) { return Vec3(x, y, z) / 1000.0; }

// The refusal's message, or "" (and the test fails) if the program was read.
std::string refusal(const std::string &program) {
    auto task = rig::task_from_gcode(program, "job.ngc", gcode_test::robot());
    if (task) {
        std::fprintf(stderr, "the program was accepted:\n%s\n", program.c_str());
        fail();
        return "";
    }
    std::printf("refused: %s\n", task.error().text().c_str());
    return task.error().text();
}

void expect_in(const std::string &message, const char *part) {
    if (message.find(part) == std::string::npos) {
        std::fprintf(stderr, "message lacks \"%s\": %s\n", part, message.c_str());
        fail();
    }
}

// In G91 each move adds to where the program has put the tool, even one too short (1 um or
// less, a 3-decimal post's X0.001) to be kept as a waypoint: a hundred of them end where one
// X0.1 does, and the rest of the path is not shifted.
void g91_moves_finer_than_a_waypoint_keep_their_increments(void **) {
    const std::string head = "G21 G90 G94 G64 P0.1\nG0 X350 Y0 Z150\nG1 Z100 F1200\nG91\n";
    std::string fine;
    for (int i = 0; i < 100; ++i)
        fine += "X0.001\n";
    const rig::Task one = gcode_test::task(head + "X0.1\nG90 Y20\nM2\n");
    const rig::Task many = gcode_test::task(head + fine + "G90 Y20\nM2\n");
    const Vec3 end = mm(350.1, 20, 100);
    const double off_one = (one.waypoints.back() - end).norm();
    const double off_many = (many.waypoints.back() - end).norm();
    std::printf("end point off (350.1, 20, 100) mm: one X0.1 %.3g m, 100 x X0.001 %.3g m, "
                "%zu waypoints\n", off_one, off_many, many.waypoints.size());
    assert_true(off_one < 1e-12);
    assert_true(off_many < 1e-12); // 100 um off when the dropped increments are lost
    // The move before the last ends at X 350.1 too: no waypoint lies beyond it.
    const Vec3 before_last = many.waypoints[many.waypoints.size() - 2];
    assert_true(std::fabs(before_last[0] - 0.3501) < 1e-12);
    for (const Vec3 &w : many.waypoints)
        assert_true(w[0] < 0.3501 + 1e-12);
}

// RS274/NGC and Fanuc: the program lies between two '%' lines; what follows the second is not
// read, however it reads.
void closing_percent_ends_the_program(void **) {
    const std::string program = "%\nG21 G90 G94 G64 P0.1\nG0 X350 Y0 Z150\nG1 Z100 F1200\n"
                                "X400\n%\n";
    for (const char *after : {"Y40\n", "G2 X1 Y1 I1\n", "$garbage\n"}) {
        const rig::Task task = gcode_test::task(program + after);
        assert_int_equal(task.waypoints.size(), 3);
        assert_true((task.waypoints.back() - mm(400, 0, 100)).norm() < 1e-12);
    }
    // With no opening '%', a '%' after the first block ends the program too (end of tape).
    const rig::Task tail = gcode_test::task("G21 G90 G94 G64 P0.1\nG0 X350 Y0 Z150\n"
                                            "G1 Z100 F1200\nX400\n%\nY40\n");
    assert_int_equal(tail.waypoints.size(), 3);
    // A '%' on a line with a word is still refused.
    expect_in(refusal("%\nG21 G90 G64 P1 F600\nG1 X350 Y0 Z100 %\n"), "job.ngc:3: '%'");
}

} // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(g91_moves_finer_than_a_waypoint_keep_their_increments),
        cmocka_unit_test(closing_percent_ends_the_program),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
