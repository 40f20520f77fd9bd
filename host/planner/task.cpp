#include "task.hpp"

namespace rig {

std::string where(const Task &task, const std::string &field) {
    const auto it = task.lines.find(field);
    std::string out = task.file;
    if (it != task.lines.end() && it->second > 0)
        out += ":" + std::to_string(it->second);
    return out + ": " + field;
}

const char *corner_rule_name(CornerRule rule) {
    switch (rule) {
    case CornerRule::tube: return "tube";
    case CornerRule::vertex: return "vertex";
    case CornerRule::paper_printed: return "paper-printed";
    case CornerRule::paper_reported: return "paper-reported";
    }
    return "?";
}

} // namespace rig
