#pragma once
// The rules every rig TOML file is read by (task, robot and device files), in one place so
// that they cannot drift apart: a section is exactly one table (not [[name]], not name = ...),
// a number is read exactly or refused, and a value echoed in a message is kept short.

#include <optional>
#include <string>

#include <toml++/toml.h>

namespace rig::toml_rules {

// What a node is, as a message says it: "a table", "an array of tables", "an array",
// "a string", "a number", "a boolean", "a date or time".
const char *kind(const toml::node &node);

// "" if node is one table; else why it is not the table [name] must be: an array of tables
// ([[name]]) or a value (name = ...).
std::string table_problem(const toml::node &node, const std::string &name);

// "" if node is an array of tables (each [[name]] one element); else what it is instead.
std::string array_of_tables_problem(const toml::node &node, const std::string &name);

// The number node holds, exactly: a float, or an integer that a double holds exactly
// (|n| <= 2^53). Otherwise nothing, and problem says why (not a number; an integer a double
// cannot hold, with what to write instead).
std::optional<double> exact_number(const toml::node &node, std::string &problem);

// A node's value as TOML writes it, cut to kMaxShown characters (a 100 MB string is not
// echoed whole into a terminal or a log).
constexpr std::size_t kMaxShown = 60;
std::string shown(const toml::node &node);
// Text cut the same way: the first kMaxShown characters, then "... (N characters)".
std::string shortened(const std::string &text);

} // namespace rig::toml_rules
