// Every G-code refusal names file:line, the word and why, before anything is planned: each
// unsupported word, each missing setting, each bad value, each unreachable point.

#include "gcode_support.hpp" // last: see there

#include <initializer_list>

namespace {

// "G21 G90 F600" on line 1, "G64 P1" on line 2, then the program's lines from line 3.
std::string program(const std::string &lines) {
    return "G21 G90 F600\nG64 P1\n" + lines;
}

const char *start = "G1 X350 Y0 Z100\n"; // a reachable start point

void expect_refusal(const std::string &text, std::initializer_list<const char *> parts,
                    const rig::Task &onto = gcode_test::robot()) {
    auto task = rig::task_from_gcode(text, "job.ngc", onto);
    std::string message = task ? "" : task.error().text();
    if (task) { // the corners are fitted when the path is built
        auto path = rig::build_path(task.value());
        message = path ? "" : path.error().text();
    }
    if (message.empty()) {
        std::fprintf(stderr, "the program was accepted:\n%s\n", text.c_str());
        fail();
        return;
    }
    std::printf("refused: %s\n", message.c_str());
    for (const char *part : parts)
        if (message.find(part) == std::string::npos) {
            std::fprintf(stderr, "message lacks \"%s\"\n", part);
            fail();
        }
}

void refuses_arcs(void **) {
    expect_refusal(program(std::string(start) + "G2 X360 Y10 I5 J5\n"),
                   {"job.ngc:4: G2", "arcs are not yet supported"});
    expect_refusal(program(std::string(start) + "G3 X360 Y10 R5\n"),
                   {"job.ngc:4: G3", "arcs are not yet supported"});
    expect_refusal(program(std::string(start) + "G1 X360 I5\n"),
                   {"job.ngc:4: I5", "arcs (G2/G3) are not yet supported"});
}

void refuses_offsets_and_cycles(void **) {
    expect_refusal(program("G43 H1\n"), {"job.ngc:3: G43", "tool-length offsets"});
    expect_refusal(program("G92 X0\n"), {"job.ngc:3: G92", "coordinate offsets"});
    expect_refusal(program("G52 X5\n"), {"job.ngc:3: G52", "coordinate offsets"});
    expect_refusal(program("G55\n"), {"job.ngc:3: G55", "coordinate systems"});
    expect_refusal(program("G81 X1 Y1 Z-1 R1\n"), {"job.ngc:3: G81", "canned cycles"});
    expect_refusal(program("G41 D1\n"), {"job.ngc:3: G41", "cutter radius compensation"});
    expect_refusal(program("G28\n"), {"job.ngc:3: G28", "home position"});
    expect_refusal(program("G4 P1\n"), {"job.ngc:3: G4", "dwell"});
    expect_refusal(program("G38.2 Z-10\n"), {"job.ngc:3: G38.2", "probing"});
    expect_refusal(program("G7\n"), {"job.ngc:3: G7", "lathe"});
    expect_refusal(program("G12\n"), {"job.ngc:3: G12", "not a code rig reads"});
}

void refuses_subroutines_and_expressions(void **) {
    expect_refusal(program("O100 sub\n"), {"job.ngc:3: O", "o-words", "O100sub"});
    expect_refusal(program("#1 = 5\n"), {"job.ngc:3: #", "parameters", "#1=5"});
    expect_refusal(program("G1 X[1 + 2]\n"), {"job.ngc:3: X", "expressions", "X[1+2]"});
    expect_refusal(program("G1 X#1\n"), {"job.ngc:3: X", "parameters"});
    expect_refusal(program("[1]\n"), {"job.ngc:3: [", "expressions"});
}

void refuses_feed_modes_and_bad_feeds(void **) {
    expect_refusal(program("G93\n"), {"job.ngc:3: G93", "inverse-time", "G94"});
    expect_refusal(program("G95\n"), {"job.ngc:3: G95", "per revolution"});
    expect_refusal(program(std::string(start) + "G1 X360 F0\n"), {"job.ngc:4: F0", "positive", "found 0"});
    expect_refusal(program(std::string(start) + "G1 X360 F-5\n"), {"job.ngc:4: F-5", "positive", "-5"});
    expect_refusal("G21 G64 P1\nG1 X350 Y0 Z100\nG1 X360\n",
                   {"job.ngc:3: G1", "no feed rate in force"});
    expect_refusal("G21 G64 P1\nG1 X350 Y0 Z100\nG1 X360 F600\nG1 X370 Y5 F0\n",
                   {"job.ngc:4: F0", "positive"});
    expect_refusal("F600\n", {"job.ngc:1: F600", "no units in force"});
}

void refuses_moves_without_what_they_need(void **) {
    expect_refusal(program("G91\nG1 X350 Y0 Z100\n"),
                   {"job.ngc:4: X350", "incremental move (G91) before the position is known"});
    expect_refusal(program("G1 X350 Y0\n"), {"job.ngc", "no start point", "never give Z"});
    expect_refusal(program("G0 Y0\n"), {"job.ngc", "no start point", "never give X and Z"});
    expect_refusal(program("G0 Z150\nG91\nG1 X10 Y0\n"),
                   {"job.ngc:5: X10", "incremental move (G91) before the position is known"});
    expect_refusal(program("X350 Y0 Z100\n"), {"job.ngc:3: X350", "no motion mode"});
    expect_refusal("G1 X350 Y0 Z100 F600\n", {"job.ngc:1: F600", "no units in force"});
    expect_refusal("G1 X350 Y0 Z100\n", {"job.ngc:1: X350", "no units in force"});
    auto slow = rig::parse_robot(
        gcode_test::without(gcode_test::robot_toml(), "rapid_velocity = 0.5\n"), "cell.toml");
    assert_true(slow.ok());
    expect_refusal(program(std::string(start) + "G0 X360\n"),
                   {"job.ngc:4: G0", "motion.rapid_velocity", "cell.toml"}, slow.value());
    expect_refusal("G21 F600\nG1 X350 Y0 Z100\nG1 X380\nG1 Y30\n",
                   {"job.ngc:4: G1", "no blending tolerance", "line 3"});
    expect_refusal(program(start), {"job.ngc", "no path"});
}

void refuses_bad_tolerances(void **) {
    expect_refusal("G21 G64\n", {"job.ngc:1: G64", "without P"});
    expect_refusal("G21 G64 P0\n", {"job.ngc:1: P0", "positive", "G61"});
    expect_refusal("G21 G64 P-1\n", {"job.ngc:1: P-1", "positive", "-1"});
    expect_refusal("G64 P1\n", {"job.ngc:1: P1", "no units in force"});
    expect_refusal("G21 P1\n", {"job.ngc:1: P1", "only read with G64"});
    expect_refusal("G21 G64 P1 Q0.1\n", {"job.ngc:1: Q0.1", "naive CAM"});
    auto reserved = rig::parse_robot(rig_test::edit(gcode_test::robot_toml(), "[corner]\n", "[corner]\ntracking_reserve = 0.001\n"),
                                     "cell.toml");
    assert_true(reserved.ok());
    expect_refusal("G21 G64 P0.5\n", {"job.ngc:1: P0.5", "tracking_reserve", "1 mm"},
                   reserved.value());
}

void refuses_words_that_are_not_read(void **) {
    expect_refusal(program("G1 A10\n"), {"job.ngc:3: A10", "three axes"});
    expect_refusal(program("E5\n"), {"job.ngc:3: E5", "not read"});
    expect_refusal(program("M6 T1\n"), {"job.ngc:3: M6", "tool changes"});
    expect_refusal(program("M0\n"), {"job.ngc:3: M0", "pauses"});
    expect_refusal(program("M64 P1\n"), {"job.ngc:3: M64", "digital output"});
    expect_refusal(program("M98\n"), {"job.ngc:3: M98", "not a code rig reads"});
    expect_refusal(program("G1 X1 X2\n"), {"job.ngc:3: X2", "a second X"});
    expect_refusal(program("G0 G1 X1\n"), {"job.ngc:3: G1", "modal group"});
    expect_refusal(program("M3 M5\n"), {"job.ngc:3: M5", "modal group"});
    expect_refusal(program("M8 M9\n"), {"job.ngc:3: M9", "M7 or M8"});
    expect_refusal(program("T1.5\n"), {"job.ngc:3: T1.5", "whole number"});
    expect_refusal(program("S-3\n"), {"job.ngc:3: S-3", "negative"});
}

void refuses_what_cannot_be_lexed(void **) {
    expect_refusal(program("G1 X1 (open comment\n"), {"job.ngc:3: (", "not closed"});
    expect_refusal(program("(a (nested) comment)\n"), {"job.ngc:3: (", "another '('"});
    expect_refusal(program("G1 X1 $\n"), {"job.ngc:3: '$'", "unexpected character"});
    expect_refusal(program("G1 X1.2.3\n"), {"job.ngc:3: '.'", "unexpected character", ".3"});
    expect_refusal(program("G1 X\n"), {"job.ngc:3: X", "a number must follow"});
    expect_refusal(program("G1 X1%\n"), {"job.ngc:3: '%'", "unexpected"});
    expect_refusal(program(std::string("G1 X\x01") + "\n"), {"job.ngc:3: X", "a number must follow"});
    expect_refusal(program(std::string("\x80") + "\n"), {"job.ngc:3: byte 0x80"});
}

void refuses_what_the_arm_cannot_do(void **) {
    expect_refusal(program(std::string(start) + "G1 X900\n"),
                   {"job.ngc:4: G1 X900", "unreachable"});
    expect_refusal(program(std::string(start) + "G1 X380\nG1 X360\n"),
                   {"job.ngc:4: G1 X380", "reversal corner"});
    // A corner too tight for its G64 P (the corner rule's tangent does not fit), with
    // corner.fit = "refuse" (the default, "shrink", narrows it instead).
    rig::Task refusing = gcode_test::robot();
    refusing.corner_fit = rig::CornerFit::refuse;
    expect_refusal("G21 G90 F600 G64 P20\n" + std::string(start) + "G1 X352\nG1 Y2\n",
                   {"job.ngc:3: G1 X352", "segment too short"}, refusing);
}

} // namespace

int main() {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(refuses_arcs),
        cmocka_unit_test(refuses_offsets_and_cycles),
        cmocka_unit_test(refuses_subroutines_and_expressions),
        cmocka_unit_test(refuses_feed_modes_and_bad_feeds),
        cmocka_unit_test(refuses_moves_without_what_they_need),
        cmocka_unit_test(refuses_bad_tolerances),
        cmocka_unit_test(refuses_words_that_are_not_read),
        cmocka_unit_test(refuses_what_cannot_be_lexed),
        cmocka_unit_test(refuses_what_the_arm_cannot_do),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
