#include "gcode_lexer.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace rig {

std::string GcodeBlock::text() const {
    std::string out;
    for (const GcodeWord &w : words)
        out += (out.empty() ? "" : " ") + w.text;
    return out;
}

namespace {

Error refuse(const std::string &file, int line, const std::string &word,
             const std::string &why) {
    return Error{file + ":" + std::to_string(line) + ": " + word, why};
}

std::string show_char(char c) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x21 && u < 0x7f)
        return std::string("'") + c + "'";
    char buf[16];
    std::snprintf(buf, sizeof buf, "byte 0x%02x", u);
    return buf;
}

// A line with its comments removed and, as RS274/NGC allows, the spaces inside and between
// words too ("X 1 0" is X10). Refuses a comment left open or one holding '('.
Expected<std::string> strip_line(const std::string &raw, const std::string &file, int line) {
    std::string out;
    for (std::size_t i = 0; i < raw.size(); ++i) {
        const char c = raw[i];
        if (c == ';')
            break; // the rest of the line is a comment
        if (c == '(') {
            const std::size_t close = raw.find(')', i + 1);
            const std::size_t nested = raw.find('(', i + 1);
            if (close == std::string::npos)
                return refuse(file, line, "(", "comment not closed: a ')' is missing on the line");
            if (nested < close)
                return refuse(file, line, "(", "a comment may not hold another '('");
            i = close;
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r')
            continue;
        out += c;
    }
    return out;
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// The number after a word's letter, from clean[i]: [+-] digits [. digits] or [+-] . digits.
// Returns its length (0: none).
std::size_t number_length(const std::string &clean, std::size_t i) {
    std::size_t j = i;
    if (j < clean.size() && (clean[j] == '+' || clean[j] == '-'))
        ++j;
    std::size_t digits = 0;
    while (j < clean.size() && is_digit(clean[j])) {
        ++j;
        ++digits;
    }
    if (j < clean.size() && clean[j] == '.') {
        ++j;
        while (j < clean.size() && is_digit(clean[j])) {
            ++j;
            ++digits;
        }
    }
    return digits > 0 ? j - i : 0;
}

// The UTF-8 byte-order mark some Windows editors write at the start of a file.
const char kByteOrderMark[] = "\xef\xbb\xbf";

// A block that is only a program number, O<digits> (Fanuc, Haas, Mastercam write one first).
bool is_program_number(const std::string &clean) {
    if (clean.size() < 2 || (clean[0] != 'O' && clean[0] != 'o'))
        return false;
    for (std::size_t i = 1; i < clean.size(); ++i)
        if (!is_digit(clean[i]))
            return false;
    return true;
}

} // namespace

Expected<std::vector<GcodeBlock>> lex_gcode(const std::string &text, const std::string &file) {
    std::vector<GcodeBlock> blocks;
    int line = 0;
    // A BOM before the first line is the file's encoding, not part of the program.
    std::size_t start = text.compare(0, 3, kByteOrderMark) == 0 ? 3 : 0;
    bool opened = false; // a '%' line began the program
    while (start <= text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string::npos)
            end = text.size();
        const std::string raw = text.substr(start, end - start);
        start = end + 1;
        ++line;
        auto stripped = strip_line(raw, file, line);
        if (!stripped)
            return stripped.error();
        const std::string &clean = stripped.value();
        if (clean.empty())
            continue; // blank or a comment
        if (clean == "%") {
            // RS274/NGC and Fanuc: the program lies between two '%' lines, and what follows
            // the second is not read. A '%' after the first block ends it too (end of tape).
            if (opened || !blocks.empty())
                break;
            opened = true;
            continue;
        }
        if (is_program_number(clean))
            continue; // "O1001 (NAME)": the program's number, no meaning to the motion
        if (clean[0] == '/')
            continue; // block delete: the line is skipped (LinuxCNC with the switch on)
        GcodeBlock block;
        block.line = line;
        for (std::size_t i = 0; i < clean.size();) {
            const char c = clean[i];
            if (c == '#')
                return refuse(file, line, "#", "parameters (#1 = ...) are not supported, found \"" +
                                                   clean.substr(i) + "\"");
            if (c == '[')
                return refuse(file, line, "[", "expressions ([...]) are not supported, found \"" +
                                                   clean.substr(i) + "\"");
            if (clean.compare(i, 3, kByteOrderMark) == 0)
                return refuse(file, line, "byte 0xef",
                              "a UTF-8 byte-order mark is only read at the start of the file");
            if (!std::isalpha(static_cast<unsigned char>(c)))
                return refuse(file, line, show_char(c),
                              "unexpected character: a word is a letter and a number, found \"" +
                                  clean.substr(i) + "\"");
            const char letter = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
            if (letter == 'O')
                return refuse(file, line, "O",
                              "o-words (subroutines, loops, conditions) are not supported, found "
                              "\"" + clean.substr(i) + "\"");
            const std::size_t n = number_length(clean, i + 1);
            if (n == 0) {
                const char next = i + 1 < clean.size() ? clean[i + 1] : 0;
                const std::string why = next == '#' || next == '['
                                            ? "parameters and expressions are not supported"
                                            : "a number must follow the letter";
                return refuse(file, line, std::string(1, letter),
                              why + ", found \"" + clean.substr(i) + "\"");
            }
            GcodeWord word;
            word.letter = letter;
            word.text = std::string(1, letter) + clean.substr(i + 1, n);
            word.value = std::strtod(clean.substr(i + 1, n).c_str(), nullptr);
            if (!std::isfinite(word.value))
                return refuse(file, line, word.text, "the number is too large");
            block.words.push_back(word);
            i += 1 + n;
        }
        blocks.push_back(block);
    }
    return blocks;
}

} // namespace rig
