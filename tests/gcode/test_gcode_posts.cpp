// What CAM post-processors write (review 8b, notes/review8-gcode.md): a start point from
// partial first moves, G91 moves finer than a waypoint keep their increments, the closing '%' ends the program, a program number, the
// safe-start line's no-op modes and a byte-order mark are read, and a program of one straight
// move plans without an allowance it never gave.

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

// Posts begin with a partial move: Grbl, laser and plasma posts with G0 Z5, Fusion and Haas
// with G0 X Y and then G43 Z H1. The start point is where X, Y and Z are first all given (the
// moves that give them start from wherever the robot is, so they are not planned).
void start_point_from_partial_moves(void **) {
    const rig::Task task = gcode_test::task("G21 G90 G94 G64 P0.1 F1200\nG0 Z150\nG0 X350 Y0\n"
                                            "G1 Z100\nX400\nM2\n");
    assert_int_equal(task.waypoints.size(), 3);
    assert_true((task.waypoints[0] - mm(350, 0, 150)).norm() < 1e-12);
    assert_true((task.waypoints[1] - mm(350, 0, 100)).norm() < 1e-12);
    assert_true((task.waypoints[2] - mm(400, 0, 100)).norm() < 1e-12);
    // The start point's name is the line that completed it; the moves are named by their own.
    assert_int_equal(task.waypoint_names.size(), 3);
    assert_int_equal(task.lines.at(task.waypoint_names[0]), 3);
    assert_int_equal(task.lines.at(task.waypoint_names[1]), 4);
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

// "O1001 (NAME)" after the opening '%', as every Fanuc, Haas and Mastercam post writes it: a
// program number, skipped; O-words that are subroutines, loops or conditions are refused.
void program_number_is_skipped(void **) {
    const std::string moves = "G21 G90 G94 G64 P0.1\nG0 X350 Y0 Z150\nG1 Z100 F1200\nX400\n";
    const rig::Task task = gcode_test::task("%\nO1001 (BEAD)\n" + moves + "M30\n%\n");
    assert_int_equal(task.waypoints.size(), 3);
    assert_int_equal(task.lines.at("G1 Z100 F1200"), 5); // line numbers unchanged
    assert_int_equal(gcode_test::task("o0042\n" + moves).waypoints.size(), 3);
    for (const char *o : {"o100 sub\n", "O100 if [1 GT 0]\n", "o100 call\n", "O1001 G21\n",
                          "O\n"}) {
        const std::string message = refusal(moves + o);
        expect_in(message, "job.ngc:5: O");
    }
    expect_in(refusal(moves + "o100 sub\n"), "o-words");
}

// A post's safe-start line: the arc centre mode (G90.1, G91.1: arcs are refused anyway) and
// the cancels of scaling (G50), polar coordinates (G15) and rotation (G69) change nothing rig
// reads, as G40, G49 and G80 do not.
void safe_start_line_is_read(void **) {
    const std::string moves = "G0 X350 Y0 Z150\nG1 Z100 F1200\nX400\nY20\nM2\n";
    const rig::Task fusion =
        gcode_test::task("G21\nG90 G54 G64 P0.05 G50 G17 G40 G80 G94 G91.1 G49\n" + moves);
    assert_int_equal(fusion.waypoints.size(), 4);
    assert_true(std::fabs(fusion.corner_rho.at(0) - 0.05e-3) < 1e-15);
    const rig::Task haas = gcode_test::task("G21 G90 G64 P0.05\nG15 G69\nG90.1\n" + moves);
    assert_int_equal(haas.waypoints.size(), 4);
    expect_in(refusal("G21 G90.1 G91.1\n"), "job.ngc:1: G91.1");
    expect_in(refusal("G21 G90.1 G91.1\n"), "modal group");
    // A lathe's G50 sets coordinates or the spindle limit: refused with them.
    expect_in(refusal("G21 G64 P1 F600\nG1 X350 Y0 Z100\nG50 X0\n"), "job.ngc:3: G50");
    expect_in(refusal("G21 G50 S2000\n"), "spindle limit");
}

// A UTF-8 byte-order mark before the first line is skipped; one anywhere else is refused,
// named as what it is.
void byte_order_mark_at_the_start(void **) {
    const std::string moves = "G21 G90 G94 G64 P0.1\nG0 X350 Y0 Z150\nG1 Z100 F1200\nX400\n";
    const rig::Task task = gcode_test::task("\xef\xbb\xbf" + moves);
    assert_int_equal(task.waypoints.size(), 3);
    assert_int_equal(task.lines.at("X400"), 4);
    const std::string message = refusal(moves + "\xef\xbb\xbfY20\n");
    expect_in(message, "job.ngc:5: byte 0xef");
    expect_in(message, "byte-order mark");
}

// One straight seam, no corners, no G64 P and no motion.allowance: the line has no allowance
// (as one between exact stops), so its samples are held to the path and the chord between
// them to nothing; it plans. Under G64 P the line takes that tolerance.
void one_straight_move_plans(void **) {
    const std::string seam = "G21 G90 G94\nG0 X350 Y0 Z100\nM3 S150\nG1 X400 F600\nM5\nM2\n";
    const rig::Task task = gcode_test::task(seam); // refused under motion.sample_period before
    assert_true(task.exact_line);
    auto plan = rig::plan_paper(task);
    assert_true(static_cast<bool>(plan));
    const rig::Measures &m = plan->measures;
    std::printf("seam: samples %.3g m off the line (ratio %.3g), chords %.3g m (ratio %.3g)\n",
                m.max_deviation, m.deviation_ratio, m.max_chord_deviation,
                m.chord_deviation_ratio);
    assert_true(plan->within_allowance());
    assert_true(m.max_deviation < rig::exact_stop_tolerance);
    assert_true(m.chord_deviation_ratio == 0.0); // held to no allowance
    const rig::Task toleranced = gcode_test::task("G21 G64 P0.1\n" + seam);
    assert_false(toleranced.exact_line);
    assert_true(std::fabs(toleranced.allowance - 0.1e-3) < 1e-15);
    assert_true(std::fabs(rig::line_rho(toleranced, 0) - 0.1e-3) < 1e-15);
    // The tolerance is the one in force when the move was read, not at the program's end.
    const rig::Task exact_then_g64 =
        gcode_test::task("G21 G61\nG0 X350 Y0 Z100\nG1 X360 F600\nG64 P1\nM30\n");
    assert_true(exact_then_g64.exact_line);
    const rig::Task g64_then_exact =
        gcode_test::task("G21 G64 P0.1\nG0 X350 Y0 Z100\nG1 X360 F600\nG61\nM30\n");
    assert_false(g64_then_exact.exact_line);
    assert_true(std::fabs(g64_then_exact.allowance - 0.1e-3) < 1e-15);
}

} // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(start_point_from_partial_moves),
        cmocka_unit_test(g91_moves_finer_than_a_waypoint_keep_their_increments),
        cmocka_unit_test(closing_percent_ends_the_program),
        cmocka_unit_test(program_number_is_skipped),
        cmocka_unit_test(safe_start_line_is_read),
        cmocka_unit_test(byte_order_mark_at_the_start),
        cmocka_unit_test(one_straight_move_plans),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
