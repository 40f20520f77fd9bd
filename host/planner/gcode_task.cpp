#include "gcode_task.hpp"

#include "gcode_lexer.hpp"
#include "measure.hpp"
#include "task_check.hpp"
#include "task_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace rig {

namespace {

std::string show(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return buf;
}

// A G or M number times ten, so G61.1 is 611; -1 for a number with more decimals.
int code_of(const GcodeWord &w) {
    const double tenths = w.value * 10.0;
    const double whole = std::round(tenths);
    return std::fabs(tenths - whole) < 1e-6 && whole >= 0 && whole < 1e5 ? static_cast<int>(whole)
                                                                         : -1;
}

// Why a G code is refused ("" when rig reads it). Codes are G x 10.
std::string refused_g(int g) {
    switch (g) {
    case 20: case 30:
        return "arcs are not yet supported: have the CAM post-processor write them as G1 "
               "segments (arc output off), or use the TOML path";
    case 40: return "dwell is not supported (it would stop the arm for a time)";
    case 50: case 51: case 52: return "splines are not supported";
    case 70: case 80: return "lathe diameter and radius modes are not supported";
    case 100: return "G10 sets offsets and tool tables, which rig does not keep";
    case 280: case 281: case 300: case 301:
        return "moves to a stored home position are not supported (the arm would move along "
               "no planned path)";
    case 330: case 331: case 760: return "spindle-synchronized motion is not supported";
    case 382: case 383: case 384: case 385: return "probing is not supported";
    case 410: case 411: case 420: case 421:
        return "cutter radius compensation is not supported (it changes the path)";
    case 430: case 431: case 432:
        return "tool-length offsets are not supported (they move the path)";
    case 520: case 920: case 921: case 922: case 923:
        return "coordinate offsets (G52, G92) are not supported (they move the path)";
    case 530: return "machine coordinates are not supported: X, Y, Z are the robot's base frame";
    case 730: case 740: case 810: case 820: case 830: case 840: case 850: case 860: case 870:
    case 880: case 890: case 980: case 990:
        return "canned cycles are not supported";
    case 930: return "inverse-time feed (G93) is not supported: give F in units per minute (G94)";
    case 950: return "feed per revolution (G95) is not supported: give F in units per minute (G94)";
    case 960: return "constant surface speed (G96) is not supported";
    default: break;
    }
    if (g >= 550 && g <= 593)
        return "other coordinate systems than G54 are not supported (they move the path)";
    return "is not a code rig reads (docs/gcode.md lists them)";
}

// Modal groups of the G codes rig reads, to refuse two of one group in a block.
int group_of(int g) {
    switch (g) {
    case 0: case 10: return 1;              // motion
    case 170: case 180: case 190: return 2; // plane (arcs only: no effect on lines)
    case 200: case 210: return 6;           // units
    case 900: case 910: return 3;           // distance
    case 901: case 911: return 4;           // arc distance (arcs only: no effect on lines)
    case 610: case 611: case 640: return 13; // path control
    default: return 0; // G15, G40, G49, G50, G54, G69, G80, G94, G97: the defaults
    }
}

// Read, and with no effect on the straight moves rig plans: the plane and arc distance modes
// (arcs are refused), and the cancels a post's safe-start line writes (polar coordinates
// G15, cutter compensation G40, tool length G49, scaling G50, rotation G69, canned cycles
// G80), each the state rig plans in anyway.
bool is_read_g(int g) {
    static const std::set<int> read = {0,   10,  150, 170, 180, 190, 200, 210, 400, 490, 500,
                                       540, 610, 611, 640, 690, 800, 900, 901, 910, 911, 940,
                                       970};
    return read.count(g) > 0;
}

std::string refused_m(int m) {
    switch (m) {
    case 0: case 10: case 600: return "program pauses are not supported (they wait for an operator)";
    case 60: return "tool changes (M6) are not supported (they move the arm)";
    case 620: case 630: case 640: case 650:
        return "digital output words are not yet supported: use M3/M5 (output 0) or "
               "M7/M8/M9 (outputs 1, 2)";
    default: return "is not a code rig reads (docs/gcode.md lists them)";
    }
}

class Reader {
public:
    Reader(const std::string &file, Task &task) : file_(file), task_(task) {}

    Expected<bool> block(const GcodeBlock &b);
    bool ended() const { return ended_; }
    Expected<bool> finish();

private:
    Error refuse(int line, const std::string &word, const std::string &why) const {
        return Error{file_ + ":" + std::to_string(line) + ": " + word, why};
    }
    Expected<bool> move(const GcodeBlock &b, const GcodeWord *axis[3], int motion_line_word);
    void event(const GcodeBlock &b, const std::string &word, std::uint16_t output, bool on,
               double value);
    double length(double value) const { return value / per_metre_; }

    const std::string &file_;
    Task &task_;
    double per_metre_ = 0; // program units per metre: 1000 (G21) or 1 / 0.0254 (G20); 0 unset
    bool incremental_ = false;
    int motion_ = -1;  // 0 (G0) or 10 (G1); -1 none yet
    double feed_ = 0;  // m/s, 0: no F yet
    int blend_ = -1;   // 610 (G61, exact stop) or 640 (G64 P); -1: motion.allowance if given
    double tolerance_ = 0; // m, with G64
    double spindle_speed_ = 0;
    bool spindle_on_ = false;
    bool ended_ = false;
    // Where the program has put the tool: a G91 move adds to it. It moves on with a move too
    // short to keep as a waypoint, so that the next increment starts from it.
    Vec3 position_ = Vec3::Zero();
    // Before the start point: the axes the moves so far have given (in G90), each at
    // position_. Posts begin with a partial move (G0 Z5, or G0 X Y then Z on a line of its own).
    bool known_[3] = {false, false, false};
    // The blending in force when the first move from the start point is read: a program of
    // that one move has no corner to give it to, and its line takes it (finish).
    int first_blend_ = -1;
    double first_tolerance_ = 0;
    std::vector<int> segment_lines_; // the program line of each move
};

void Reader::event(const GcodeBlock &b, const std::string &word, std::uint16_t output, bool on,
                   double value) {
    Task::Event e;
    // Where the tool is when the word is read: the end of the last move (the start point
    // before the first), which is also where the move of this block begins.
    e.waypoint = task_.waypoints.empty() ? 0 : task_.waypoints.size() - 1;
    e.output = output;
    e.on = on;
    e.value = value;
    e.word = word;
    e.line = b.line;
    task_.events.push_back(e);
}

Expected<bool> Reader::block(const GcodeBlock &b) {
    const GcodeWord *axis[3] = {nullptr, nullptr, nullptr};
    const GcodeWord *feed = nullptr, *p = nullptr, *s = nullptr, *t = nullptr;
    std::set<char> seen;
    std::set<int> groups;
    std::vector<const GcodeWord *> gs, ms;
    int motion_word = -1; // the block's G0 or G1
    for (const GcodeWord &w : b.words) {
        const char L = w.letter;
        if (L != 'G' && L != 'M' && !seen.insert(L).second)
            return refuse(b.line, w.text, std::string("a second ") + L + " word in one block");
        switch (L) {
        case 'N': break; // a line number: no meaning to the motion
        case 'X': axis[0] = &w; break;
        case 'Y': axis[1] = &w; break;
        case 'Z': axis[2] = &w; break;
        case 'F': feed = &w; break;
        case 'P': p = &w; break;
        case 'S': s = &w; break;
        case 'T': t = &w; break;
        case 'G': {
            const int g = code_of(w);
            if (g < 0 || !is_read_g(g))
                return refuse(b.line, w.text, refused_g(g));
            const int group = group_of(g);
            if (group != 0 && !groups.insert(group).second)
                return refuse(b.line, w.text, "two G words of one modal group in one block");
            if (group == 1)
                motion_word = g;
            gs.push_back(&w);
            break;
        }
        case 'M': {
            const int m = code_of(w);
            const bool read = m == 20 || m == 300 || (m >= 30 && m <= 50 && m % 10 == 0) ||
                              m == 70 || m == 80 || m == 90;
            if (!read)
                return refuse(b.line, w.text, refused_m(m));
            ms.push_back(&w);
            break;
        }
        case 'A': case 'B': case 'C': case 'U': case 'V': case 'W':
            return refuse(b.line, w.text, "the arm has three axes, X, Y and Z: no " +
                                              std::string(1, L) + " axis");
        case 'I': case 'J': case 'K': case 'R':
            return refuse(b.line, w.text, "arc words: arcs (G2/G3) are not yet supported");
        case 'Q':
            return refuse(b.line, w.text, "Q is not supported (G64 Q, the naive CAM detector, "
                                          "would merge segments)");
        default:
            return refuse(b.line, w.text, std::string("the ") + L + " word is not read by rig "
                                                                   "(docs/gcode.md lists them)");
        }
    }
    for (const GcodeWord *w : gs)
        if (code_of(*w) == 500 && (axis[0] || axis[1] || axis[2] || s))
            return refuse(b.line, w->text, "G50 is read only as scaling off (a mill's G50): "
                                           "with X, Y, Z or S it sets a lathe's coordinates "
                                           "or spindle limit, which rig does not keep");
    // Modal settings first (RS274/NGC's order of execution): units, distance mode, path
    // control, then F, S, T and the output words, then the motion, then the program's end.
    // Units come before F so that "G21 F600" is 600 mm/min, as LinuxCNC reads it.
    bool blend_set = false;
    for (const GcodeWord *w : gs) {
        switch (code_of(*w)) {
        case 200: per_metre_ = 1.0 / 0.0254; break; // an inch is 25.4 mm exactly
        case 210: per_metre_ = 1000.0; break;
        case 900: incremental_ = false; break;
        case 910: incremental_ = true; break;
        case 610: case 611: blend_ = 610; break; // G61.1 stops at every corner too
        case 640: {
            if (!p)
                return refuse(b.line, w->text, "G64 without P: rig rounds each corner within a "
                                               "tolerance, give it (G64 P<tol>), or G61 for an "
                                               "exact stop");
            if (per_metre_ == 0)
                return refuse(b.line, p->text, "no units in force: give G20 (inch) or G21 (mm) "
                                               "before the tolerance");
            const double rho = length(p->value);
            if (!(p->value > 0))
                return refuse(b.line, p->text, "the tolerance must be positive, found " +
                                                   show(p->value) + " (G61 for an exact stop)");
            if (rho < kMinAllowance)
                return refuse(b.line, p->text, "the tolerance must be at least " +
                                                   show(kMinAllowance * 1e3) +
                                                   " mm (1 nm, what the planner's arithmetic "
                                                   "can honour), found " + show(rho * 1e3) +
                                                   " mm");
            if (!(rho > task_.tracking_reserve))
                return refuse(b.line, p->text, "the tolerance " + show(rho * 1e3) +
                                                   " mm must exceed corner.tracking_reserve (" +
                                                   show(task_.tracking_reserve * 1e3) + " mm)");
            blend_ = 640;
            tolerance_ = rho;
            blend_set = true;
            break;
        }
        default: break;
        }
    }
    if (p && !blend_set)
        return refuse(b.line, p->text, "P is only read with G64 (the blending tolerance)");
    if (feed) {
        if (per_metre_ == 0)
            return refuse(b.line, feed->text, "no units in force: give G20 (inch) or G21 (mm) "
                                              "before the feed");
        if (!(feed->value > 0))
            return refuse(b.line, feed->text, "the feed must be positive (units per minute), "
                                              "found " + show(feed->value));
        feed_ = length(feed->value) / 60.0;
    }
    if (s) {
        if (s->value < 0)
            return refuse(b.line, s->text, "the spindle speed must not be negative");
        spindle_speed_ = s->value;
        if (spindle_on_)
            event(b, s->text, 0, true, spindle_speed_);
    }
    if (t) {
        if (t->value < 0 || t->value != std::floor(t->value))
            return refuse(b.line, t->text, "the tool number must be a whole number, at least 0");
        event(b, t->text, 3, true, t->value);
    }
    bool end = false;
    std::set<int> mgroups;
    for (const GcodeWord *w : ms) {
        const int m = code_of(*w);
        // Groups: the end, the spindle, M9, M7, M8. M7 and M8 together is allowed (both
        // coolants on, as LinuxCNC reads it); M9 with either is not.
        const int group = m == 20 || m == 300 ? 0 : m <= 50 ? 1 : m == 90 ? 2 : m == 70 ? 3 : 4;
        if (!mgroups.insert(group).second)
            return refuse(b.line, w->text, "two M words of one modal group in one block");
        if (mgroups.count(2) && (mgroups.count(3) || mgroups.count(4)))
            return refuse(b.line, w->text, "M9 (coolant off) with M7 or M8 in one block");
        switch (m) {
        case 20: case 300: end = true; break;
        case 30: case 40:
            spindle_on_ = true;
            event(b, w->text, 0, true, spindle_speed_);
            break;
        case 50:
            spindle_on_ = false;
            event(b, w->text, 0, false, spindle_speed_);
            break;
        case 70: event(b, w->text, 1, true, 0); break;
        case 80: event(b, w->text, 2, true, 0); break;
        case 90:
            event(b, w->text, 1, false, 0);
            event(b, w->text, 2, false, 0);
            break;
        default: break;
        }
    }
    if (motion_word >= 0)
        motion_ = motion_word;
    if (axis[0] || axis[1] || axis[2]) {
        if (auto moved = move(b, axis, motion_word); !moved)
            return moved;
    }
    ended_ = end;
    return true;
}

Expected<bool> Reader::move(const GcodeBlock &b, const GcodeWord *axis[3], int motion_word) {
    const GcodeWord *first = axis[0] ? axis[0] : axis[1] ? axis[1] : axis[2];
    if (motion_ < 0)
        return refuse(b.line, first->text, "no motion mode in force: give G0 or G1");
    const std::string mode = motion_ == 0 ? "G0" : "G1";
    const std::string word = motion_word >= 0 ? mode : first->text;
    if (per_metre_ == 0)
        return refuse(b.line, first->text, "no units in force: give G20 (inch) or G21 (mm) "
                                           "before the first move (rig does not guess)");
    std::string name = b.text();
    if (task_.lines.count(name))
        name += " (line " + std::to_string(b.line) + ")";
    if (task_.waypoints.empty()) {
        // The start point: where the moves so far have put X, Y and Z, once all three are
        // given (in G90). The taught data begins there, at rest; the moves that gave them
        // start from wherever the robot is, which no program says, so they are not planned:
        // the runtime arms only with every joint at the start point.
        if (incremental_)
            return refuse(b.line, first->text,
                          "incremental move (G91) before the position is known: the moves "
                          "before the start point must give X, Y and Z in G90");
        for (int i = 0; i < 3; ++i) {
            if (axis[i]) {
                position_[i] = length(axis[i]->value);
                known_[i] = true;
            }
        }
        if (!(known_[0] && known_[1] && known_[2]))
            return true; // not yet a point: no waypoint, no name
        task_.waypoints.push_back(position_);
    } else {
        Vec3 to = position_;
        for (int i = 0; i < 3; ++i)
            if (axis[i])
                to[i] = incremental_ ? position_[i] + length(axis[i]->value)
                                     : length(axis[i]->value);
        position_ = to;
        // A move to within duplicate_distance of the last waypoint adds no waypoint (and no
        // corner); the position has moved on all the same.
        if ((to - task_.waypoints.back()).norm() < duplicate_distance)
            return true;
        double speed = feed_;
        if (motion_ == 0) {
            if (!(task_.rapid_velocity > 0))
                return refuse(b.line, word, "G0 needs the robot's rapid speed: set "
                                            "motion.rapid_velocity (m/s) in " + task_.file);
            speed = task_.rapid_velocity;
        } else if (!(feed_ > 0)) {
            return refuse(b.line, word, "no feed rate in force: give F (units per minute)");
        }
        if (task_.waypoints.size() >= 2) {
            // The corner where the last move ends takes the blending in force when this move
            // begins (a G64 or G61 on this block's line included).
            double rho = 0;
            if (blend_ == 640) {
                rho = tolerance_;
            } else if (blend_ < 0) {
                if (!(task_.allowance > 0))
                    return refuse(b.line, word,
                                  "no blending tolerance in force at the corner where line " +
                                      std::to_string(segment_lines_.back()) +
                                      "'s move ends: give G64 P<tol> or G61 (or "
                                      "motion.allowance in " + task_.file + ")");
                if (!(task_.allowance > task_.tracking_reserve))
                    return refuse(b.line, word, "motion.allowance in " + task_.file +
                                                    " must exceed corner.tracking_reserve");
                rho = task_.allowance;
            }
            task_.corner_rho.push_back(rho);
        }
        if (task_.segment_velocity.empty()) {
            first_blend_ = blend_;
            first_tolerance_ = tolerance_;
        }
        task_.segment_velocity.push_back(speed);
        task_.waypoints.push_back(to);
    }
    segment_lines_.push_back(b.line);
    task_.waypoint_names.push_back(name);
    task_.lines[name] = b.line;
    task_.sources[name] = file_;
    return true;
}

Expected<bool> Reader::finish() {
    if (task_.waypoints.empty() && (known_[0] || known_[1] || known_[2])) {
        std::string missing;
        for (int i = 0; i < 3; ++i)
            if (!known_[i])
                missing += std::string(missing.empty() ? "" : " and ") + "XYZ"[i];
        return Error{file_, "no start point: the moves never give " + missing +
                                " (the start point is where X, Y and Z are first all given, "
                                "in G90; a 2D program, a laser's, needs its Z given once, as "
                                "G0 Z<height> before its first move)"};
    }
    if (task_.waypoints.size() < 2)
        return Error{file_, "no path: the program needs a first move (the start point) and at "
                            "least one move from it"};
    // The largest of each, for the reports and the servo model's evaluation step; an exact
    // stop everywhere leaves only the rounding tolerance.
    double rho = 0;
    for (const double r : task_.corner_rho)
        rho = std::max(rho, r);
    if (task_.corner_rho.empty()) {
        // One move, no corner to give a tolerance to: the line takes the one in force when
        // the move was read (G64 P, else motion.allowance); under G61, or with neither, it has
        // none and is held as a line between exact stops (line_rho).
        rho = first_blend_ == 640 ? first_tolerance_ : first_blend_ < 0 ? task_.allowance : 0.0;
        task_.exact_line = !(rho > 0);
    }
    task_.allowance = rho > 0 ? rho : std::max(task_.allowance, exact_stop_tolerance);
    task_.assigned_velocity =
        *std::max_element(task_.segment_velocity.begin(), task_.segment_velocity.end());
    return true;
}

} // namespace

Expected<Task> task_from_gcode(const std::string &program_text, const std::string &program_name,
                               Task robot) {
    auto blocks = lex_gcode(program_text, program_name);
    if (!blocks)
        return blocks.error();
    Task task = std::move(robot);
    task.gcode_program = program_name;
    task.waypoints.clear();
    task.waypoint_names.clear();
    task.segment_velocity.clear();
    task.corner_rho.clear();
    task.events.clear();
    Reader reader(program_name, task);
    for (const GcodeBlock &b : blocks.value()) {
        if (auto ok = reader.block(b); !ok)
            return ok.error();
        if (reader.ended())
            break; // M2 / M30: what follows is not read
    }
    if (auto ok = reader.finish(); !ok)
        return ok.error();
    return check_task(std::move(task));
}

Expected<Task> load_gcode_task(const std::string &program_path, const std::string &robot_path) {
    auto robot = read_robot_file(robot_path);
    if (!robot)
        return robot.error();
    auto text = read_text_file(program_path, "G-code program");
    if (!text)
        return text.error();
    return task_from_gcode(text.value(), program_path, std::move(robot.value()));
}

} // namespace rig
