#include "file_checks.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>

#include <sys/stat.h>
#include <unistd.h>

namespace rig {

namespace fs = std::filesystem;

std::string input_file_problem(const std::string &path, const std::string &what)
{
    if (path.empty()) return "the " + what + " is named \"\": name a file";
    struct stat st {};
    if (stat(path.c_str(), &st) != 0) {
        return path + ": cannot open the " + what + ": " + std::strerror(errno);
    }
    if (S_ISDIR(st.st_mode)) return path + ": is a directory, not a " + what;
    if (access(path.c_str(), R_OK) != 0) {
        return path + ": cannot read the " + what + ": " + std::strerror(errno);
    }
    return "";
}

std::string output_dir_problem(const std::string &dir, const std::string &option)
{
    if (dir.empty()) return option + " \"\": name a directory for the output";
    std::error_code ec;
    fs::path absolute = fs::weakly_canonical(fs::absolute(dir, ec), ec);
    if (!ec && absolute == absolute.root_path()) {
        return option + " " + dir + ": is the root directory; name a directory of its own";
    }
    struct stat st {};
    if (stat(dir.c_str(), &st) == 0) {
        if (!S_ISDIR(st.st_mode)) return option + " " + dir + ": exists and is not a directory";
        if (access(dir.c_str(), W_OK | X_OK) != 0) {
            return option + " " + dir + ": cannot write into it: " + std::strerror(errno);
        }
        return "";
    }
    // It will be created: its nearest existing ancestor must be a directory we may write.
    fs::path ancestor = fs::path(dir).lexically_normal();
    while (true) {
        ancestor = ancestor.has_relative_path() ? ancestor.parent_path() : fs::path();
        const std::string at = ancestor.empty() ? "." : ancestor.string();
        if (stat(at.c_str(), &st) != 0) {
            if (ancestor.empty()) return option + " " + dir + ": cannot be created";
            continue;
        }
        if (!S_ISDIR(st.st_mode)) {
            return option + " " + dir + ": cannot be created: " + at + " is not a directory";
        }
        if (access(at.c_str(), W_OK | X_OK) != 0) {
            return option + " " + dir + ": cannot be created in " + at + ": " +
                   std::strerror(errno);
        }
        return "";
    }
}

std::string overwrite_problem(const std::vector<std::string> &outputs,
                              const std::vector<std::string> &inputs)
{
    for (const std::string &output : outputs) {
        struct stat out {};
        if (stat(output.c_str(), &out) != 0) continue;
        for (const std::string &input : inputs) {
            struct stat in {};
            if (input.empty() || stat(input.c_str(), &in) != 0) continue;
            if (out.st_dev == in.st_dev && out.st_ino == in.st_ino) {
                return "refusing to write " + output + ": it is the input " + input;
            }
        }
    }
    return "";
}

int run_tool(const char *tool, int failure_status, const std::function<int()> &body)
{
    int status = failure_status;
    try {
        status = body();
    } catch (const std::exception &e) {
        std::fflush(stdout);
        std::fprintf(stderr, "%s: error: %s\n", tool, e.what());
        return failure_status;
    } catch (...) {
        std::fflush(stdout);
        std::fprintf(stderr, "%s: error: an unknown exception\n", tool);
        return failure_status;
    }
    // What the tool printed must have reached its destination (a file, a pipe, /dev/full).
    std::cout.flush();
    errno = 0;
    const bool written = std::cout.good() && std::fflush(stdout) == 0 && !std::ferror(stdout);
    if (!written && status == 0) { // a failing tool has said why already
        std::fprintf(stderr, "%s: standard output: write error%s%s\n", tool,
                     errno ? ": " : "", errno ? std::strerror(errno) : "");
        return failure_status;
    }
    return status;
}

} // namespace rig
