// Writing a plan's four files: all of them are rendered in memory first, so a failure to
// render any of them writes nothing.
#include "output.hpp"

#include "taught_data_file.hpp" // host/common: write_file_atomically

#include <ostream>

namespace rig {

namespace {

// Each file beside its target, then renamed into place: a reader sees the old file or the
// whole new one.
Expected<bool> write_file(const std::string &path, const void *data, std::size_t size) {
    std::string error;
    bool ok = write_file_atomically(
        path,
        [&](std::ostream &out) {
            out.write(static_cast<const char *>(data), static_cast<std::streamsize>(size));
            return static_cast<bool>(out);
        },
        error);
    if (!ok)
        return Error{"", error}; // error names the file
    return true;
}

} // namespace

Expected<bool> write_outputs(const Plan &plan, const std::string &dir) {
    auto rtd = taught_data_bytes(plan);
    if (!rtd)
        return rtd.error();
    const std::string csv = csv_text(plan), txt = report_text(plan), json = report_json(plan);
    const struct {
        const char *name;
        const void *data;
        std::size_t size;
    } files[] = {{"plan.rtd", rtd->data(), rtd->size()},
                 {"plan.csv", csv.data(), csv.size()},
                 {"report.txt", txt.data(), txt.size()},
                 {"report.json", json.data(), json.size()}};
    for (const auto &f : files)
        if (auto r = write_file(dir + "/" + f.name, f.data, f.size); !r)
            return r.error();
    return true;
}

} // namespace rig
