// Writing a plan's four files. The taught data is encoded first, so a plan the format
// refuses writes nothing; each file then goes to FILE.partial and is renamed into place, so a
// reader sees the old file or the whole new one, never a part.
#include "output.hpp"

#include "taught_data_file.hpp" // host/common: write_file_atomically

#include <functional>
#include <ostream>

namespace rig {

namespace {

Expected<bool> write_file(const std::string &path,
                          const std::function<bool(std::ostream &)> &write) {
    std::string error;
    if (!write_file_atomically(path, write, error))
        return Error{"", error}; // error names the file
    return true;
}

std::function<bool(std::ostream &)> bytes_of(const void *data, std::size_t size) {
    return [data, size](std::ostream &out) {
        out.write(static_cast<const char *>(data), static_cast<std::streamsize>(size));
        return static_cast<bool>(out);
    };
}

} // namespace

Expected<bool> write_outputs(const Plan &plan, const std::string &dir) {
    if (auto fits = check_taught_data(plan); !fits)
        return fits.error();
    // Streamed from the samples as it is encoded: no copy of the samples, no bytes held.
    std::string rtd_error;
    if (auto r = write_file(dir + "/plan.rtd",
                            [&](std::ostream &out) { return write_taught_data(plan, out, rtd_error); });
        !r)
        return rtd_error.empty() ? r.error() : Error{dir + "/plan.rtd", rtd_error};
    if (auto r = write_file(dir + "/plan.csv", [&](std::ostream &out) { return write_csv(plan, out); }); !r)
        return r.error();
    const std::string txt = report_text(plan), json = report_json(plan);
    if (auto r = write_file(dir + "/report.txt", bytes_of(txt.data(), txt.size())); !r)
        return r.error();
    if (auto r = write_file(dir + "/report.json", bytes_of(json.data(), json.size())); !r)
        return r.error();
    return true;
}

} // namespace rig
