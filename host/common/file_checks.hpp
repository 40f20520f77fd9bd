#pragma once
// The checks every host tool makes on the files it is given, before any work: an input is a
// readable file (not a directory), an output directory is a directory of its own that can be
// written (never "" or "/"), and no output is one of the inputs (by file identity: the same
// device and inode, so a hard link or another spelling of the name is caught too). And the
// top of every tool: one line and an exit status for anything thrown, and standard output
// checked on the way out (a full disk or a closed pipe is an error, not a silent exit 0).

#include <functional>
#include <string>
#include <vector>

namespace rig {

// "" if path names something a tool can open as its input `what` ("task file"); else a
// sentence starting with the path: missing, a directory, unreadable.
std::string input_file_problem(const std::string &path, const std::string &what);

// "" if dir can be the output directory of option (e.g. "--out-dir"): an existing directory
// that can be written, or one that can be created (its nearest existing ancestor is a
// writable directory). Nothing is created here; "" and the root directory are refused.
std::string output_dir_problem(const std::string &dir, const std::string &option);

// "" if no path of outputs is the same file as one of inputs (st_dev and st_ino; a missing
// output is none of them); else which output would overwrite which input.
std::string overwrite_problem(const std::vector<std::string> &outputs,
                              const std::vector<std::string> &inputs);

// Runs a tool's body: anything it throws becomes one line on stderr, "<tool>: error: ...",
// and the exit status failure_status. On a normal return standard output is flushed and
// checked; if it could not be written the tool says so and returns failure_status instead
// of a success.
int run_tool(const char *tool, int failure_status, const std::function<int()> &body);

} // namespace rig
