#pragma once
// The G-code lexer: program text -> blocks of words, for the RS274/NGC subset rig reads
// (docs/gcode.md). One job: the characters of a line. It knows comments `( ... )` and `;`,
// block delete `/`, the `%` delimiter lines, and words of a letter and a number; it refuses
// what would need an interpreter (parameters `#`, expressions `[ ]`, o-word subroutines),
// naming file:line, the word and why. What the words mean is gcode_task's job.

#include "expected.hpp"

#include <string>
#include <vector>

namespace rig {

struct GcodeWord {
    char letter = 0;  // upper case
    double value = 0; // the number as written
    std::string text; // as written, spaces removed, letter upper case: "G64", "P0.5"
};

struct GcodeBlock {
    int line = 0; // 1-based line of the program
    std::vector<GcodeWord> words;
    std::string text() const; // the words joined by spaces: "G1 X10 Y0 F600"
};

// Every non-empty block of the program, in order (deleted `/` lines, comments and `%` lines
// leave no block). `file` names the program in messages.
Expected<std::vector<GcodeBlock>> lex_gcode(const std::string &text, const std::string &file);

} // namespace rig
