#include "toml_rules.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <sstream>

namespace rig::toml_rules {

const char *kind(const toml::node &node)
{
    switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array:
        return node.is_array_of_tables() && !node.as_array()->empty() ? "an array of tables"
                                                                       : "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer:
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
    }
}

std::string table_problem(const toml::node &node, const std::string &name)
{
    if (node.is_table()) return "";
    if (node.is_array_of_tables() && !node.as_array()->empty()) {
        return "must be one table [" + name + "], found an array of tables [[" + name + "]]";
    }
    return "must be a table [" + name + "], found " + kind(node) + " (" + name + " = " +
           shown(node) + ")";
}

std::string array_of_tables_problem(const toml::node &node, const std::string &name)
{
    if (node.is_array_of_tables() && !node.as_array()->empty()) return "";
    return std::string("must be tables [[") + name + "]], one per entry, found " +
           (node.is_table() ? "one table [" + name + "]" : std::string(kind(node)));
}

std::optional<double> exact_number(const toml::node &node, std::string &problem)
{
    problem.clear();
    if (const auto *f = node.as_floating_point()) return f->get();
    if (const auto *i = node.as_integer()) {
        // A double holds every integer up to 2^53 exactly, and not every one beyond.
        const std::int64_t limit = std::int64_t(1) << 53;
        const std::int64_t n = i->get();
        if (n >= -limit && n <= limit) return static_cast<double>(n);
        problem = "must be a number a double holds exactly (an integer of at most 2^53 = "
                  "9007199254740992 in size, or a float), found the integer " +
                  std::to_string(n);
        return std::nullopt;
    }
    problem = std::string("must be a number, found ") + kind(node);
    return std::nullopt;
}

std::string shortened(const std::string &text)
{
    if (text.size() <= kMaxShown) return text;
    return text.substr(0, kMaxShown) + "... (" + std::to_string(text.size()) + " characters)";
}

std::string shown(const toml::node &node)
{
    if (const auto *f = node.as_floating_point()) {
        // The shortest text that reads back as the value (11.8, not 11.800000000000001).
        char text[32];
        const auto end = std::to_chars(text, text + sizeof text, f->get()).ptr;
        return std::string(text, end);
    }
    std::ostringstream out;
    node.visit([&out](const auto &value) { out << value; });
    return shortened(out.str());
}

} // namespace rig::toml_rules
