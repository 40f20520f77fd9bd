#include "taught_data_file.hpp"

#include "file_checks.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

namespace rig {

namespace {

std::string describe_read_error(const std::string &path, const rig_td_reader &reader)
{
    std::ostringstream message;
    message << path << ": byte " << reader.error_offset;
    if (reader.error_field != nullptr) {
        message << " (" << reader.error_field;
        if (reader.error == RIG_TD_ERR_NON_FINITE_SAMPLE) {
            message << " " << reader.error_sample << ", joint " << reader.error_joint + 1;
        } else if (reader.error == RIG_TD_ERR_EVENT_CRC || reader.error == RIG_TD_ERR_BAD_EVENT) {
            message << " of event " << reader.error_sample;
        } else if (reader.error == RIG_TD_ERR_BLOCK_CRC) {
            std::uint64_t last = std::min<std::uint64_t>(
                std::uint64_t(reader.error_sample) + reader.header.block_samples,
                reader.header.sample_count);
            message << " of samples " << reader.error_sample << " to " << last - 1;
        }
        message << ")";
    }
    message << ": " << rig_td_result_text(reader.error);
    return message.str();
}

} // namespace

rig_td_header new_taught_data_header()
{
    rig_td_header header{};
    header.format_version = RIG_TD_FORMAT_VERSION;
    header.block_samples = kTaughtDataBlockSamples;
    header.stop_samples = 0;
    return header;
}

bool scan_taught_data(const std::string &path,
                      const std::function<void(const rig_td_header &)> &on_header,
                      const std::function<void(std::uint32_t, const double *)> &on_sample,
                      std::string &error)
{
    return scan_taught_data(path, on_header, nullptr, on_sample, error);
}

bool scan_taught_data(const std::string &path,
                      const std::function<void(const rig_td_header &)> &on_header,
                      const std::function<void(const rig_td_event &)> &on_event,
                      const std::function<void(std::uint32_t, const double *)> &on_sample,
                      std::string &error)
{
    if (std::string problem = input_file_problem(path, "taught-data file"); !problem.empty()) {
        error = problem;
        return false;
    }
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        error = path + ": cannot open for reading";
        return false;
    }
    // The reader holds a block of samples (2 KB at most): on the heap, not the stack.
    auto reader = std::make_unique<rig_td_reader>();
    rig_td_reader_init(reader.get());
    auto deliver = [&](rig_td_result result) {
        if (result == RIG_TD_HEADER) {
            if (on_header) on_header(reader->header);
        } else if (result == RIG_TD_EVENT) {
            if (on_event) on_event(reader->event);
        } else if (result == RIG_TD_SAMPLE) {
            if (on_sample) on_sample(reader->samples_read - 1, reader->sample);
        }
    };
    std::vector<char> chunk(64 * 1024);
    rig_td_result result = RIG_TD_NEED_MORE;
    while (result >= 0 && file) {
        file.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        std::size_t length = static_cast<std::size_t>(file.gcount());
        const auto *bytes = reinterpret_cast<const uint8_t *>(chunk.data());
        std::size_t at = 0;
        while (at < length) {
            std::size_t used = 0;
            result = rig_td_reader_feed(reader.get(), bytes + at, length - at, &used);
            at += used;
            if (result < 0) break;
            deliver(result);
        }
    }
    if (file.bad()) {
        error = path + ": read error: " + std::strerror(errno);
        return false;
    }
    // The input has ended: hand out what the last checked block still holds (a version 2 file
    // cut after a block's CRC), then judge the end.
    while (result >= 0) {
        std::size_t used = 0;
        result = rig_td_reader_feed(reader.get(), nullptr, 0, &used);
        if (result != RIG_TD_SAMPLE) break;
        deliver(result);
    }
    if (result >= 0) result = rig_td_reader_finish(reader.get());
    if (result != RIG_TD_COMPLETE) {
        error = describe_read_error(path, *reader);
        return false;
    }
    return true;
}

bool read_taught_data(const std::string &path, TaughtData &out, std::string &error)
{
    out = TaughtData{};
    bool ok = scan_taught_data(
        path,
        [&](const rig_td_header &header) {
            out.header = header;
            // Trust the header's counts for memory only as far as the file's size backs them.
            std::error_code ec;
            auto size = std::filesystem::file_size(path, ec);
            if (!ec && size == rig_td_file_size(&header)) {
                out.positions.reserve(std::size_t(header.sample_count) * header.joint_count);
            }
        },
        [&](const rig_td_event &event) { out.events.push_back(event); },
        [&](std::uint32_t, const double *q) {
            out.positions.insert(out.positions.end(), q, q + out.header.joint_count);
        },
        error);
    if (!ok) out = TaughtData{};
    return ok;
}

bool stream_taught_data(const rig_td_header &header, const std::vector<rig_td_event> &events,
                        const std::function<const double *(std::uint32_t)> &sample,
                        const std::function<bool(const uint8_t *, std::size_t)> &put,
                        std::string &error)
{
    rig_td_writer writer;
    uint8_t buffer[RIG_TD_HEADER_SIZE];
    static_assert(RIG_TD_HEADER_SIZE >= RIG_TD_WRITER_SAMPLE_MAX(RIG_MAX_JOINTS) &&
                      RIG_TD_HEADER_SIZE >= RIG_TD_EVENT_SIZE &&
                      RIG_TD_HEADER_SIZE >= RIG_TD_TRAILER_SIZE,
                  "one buffer for every piece");
    rig_td_result result = rig_td_writer_begin(&writer, &header, buffer);
    if (result != RIG_TD_HEADER) {
        error = std::string("header refused: ") + rig_td_result_text(result);
        return false;
    }
    if (events.size() != header.event_count) {
        error = std::to_string(events.size()) + " events given for an event_count of " +
                std::to_string(header.event_count);
        return false;
    }
    if (!put(buffer, RIG_TD_HEADER_SIZE)) return false;
    for (std::size_t i = 0; i < events.size(); i++) {
        result = rig_td_writer_event(&writer, &events[i], buffer);
        if (result != RIG_TD_EVENT) {
            error = "event " + std::to_string(i) + " refused: " + rig_td_result_text(result);
            return false;
        }
        if (!put(buffer, RIG_TD_EVENT_SIZE)) return false;
    }
    for (std::uint32_t k = 0; k < header.sample_count; k++) {
        std::size_t written = 0;
        result = rig_td_writer_sample(&writer, sample(k), buffer, &written);
        if (result != RIG_TD_SAMPLE) {
            error = "sample " + std::to_string(k) + " refused: " + rig_td_result_text(result);
            return false;
        }
        // The sample, and a block's CRC after the block's last sample.
        if (!put(buffer, written)) return false;
    }
    result = rig_td_writer_end(&writer, buffer);
    if (result != RIG_TD_COMPLETE) {
        error = std::string("trailer refused: ") + rig_td_result_text(result);
        return false;
    }
    return put(buffer, RIG_TD_TRAILER_SIZE);
}

bool encode_taught_data(const TaughtData &data, std::vector<uint8_t> &bytes, std::string &error)
{
    if (data.positions.size() != data.samples() * data.joints()) {
        error = std::to_string(data.positions.size()) + " positions given for " +
                std::to_string(data.samples()) + " samples of " + std::to_string(data.joints()) +
                " joints";
        return false;
    }
    bytes.clear();
    rig_td_writer check;
    uint8_t header[RIG_TD_HEADER_SIZE];
    if (rig_td_writer_begin(&check, &data.header, header) == RIG_TD_HEADER) // a valid header:
        bytes.reserve(static_cast<std::size_t>(rig_td_file_size(&data.header))); // its size
    const bool ok = stream_taught_data(
        data.header, data.events, [&](std::uint32_t k) { return data.sample(k); },
        [&](const uint8_t *piece, std::size_t size) {
            bytes.insert(bytes.end(), piece, piece + size);
            return true;
        },
        error);
    if (ok && bytes.size() != rig_td_file_size(&data.header)) {
        error = "trailer refused: the file's size differs from its header's";
        return false;
    }
    return ok;
}

bool write_taught_data(const std::string &path, const TaughtData &data, std::string &error)
{
    std::vector<uint8_t> bytes;
    if (!encode_taught_data(data, bytes, error)) {
        error = path + ": " + error;
        return false;
    }
    return write_file_atomically(
        path,
        [&](std::ostream &out) {
            out.write(reinterpret_cast<const char *>(bytes.data()),
                      static_cast<std::streamsize>(bytes.size()));
            return static_cast<bool>(out);
        },
        error);
}

bool write_file_atomically(const std::string &path,
                           const std::function<bool(std::ostream &)> &write, std::string &error)
{
    // Write beside the target and rename, so a reader never sees half a file.
    const std::string temporary = path + ".partial";
    error.clear();
    // The rename would put a regular file in place of a device, a FIFO or a socket (as root:
    // -o /dev/full would replace the device node), so only a regular file is overwritten.
    if (path.empty()) {
        error = "\"\": name a file to write";
        return false;
    }
    std::error_code ec;
    const auto kind = std::filesystem::status(path, ec).type();
    if (!ec && kind != std::filesystem::file_type::regular &&
        kind != std::filesystem::file_type::not_found) {
        error = path + ": exists and is not a regular file; name a file to write";
        return false;
    }
    bool written = false;
    {
        std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
        if (!file) {
            error = temporary + ": cannot open for writing: " + std::strerror(errno);
            return false;
        }
        written = write(file);
        file.flush();
        written = written && static_cast<bool>(file);
        file.close();
        written = written && !file.fail();
    }
    if (!written) {
        std::remove(temporary.c_str());
        if (error.empty()) error = temporary + ": cannot write";
        return false;
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
        error = path + ": cannot rename " + temporary + " into place: " + std::strerror(errno);
        std::remove(temporary.c_str());
        return false;
    }
    return true;
}

bool same_file(const std::string &a, const std::string &b)
{
    std::error_code ec;
    return std::filesystem::equivalent(a, b, ec) && !ec;
}

std::string describe_device_mismatch(const rig_td_header &plan,
                                     const rig_td_device_expectation &device)
{
    uint16_t joint = 0;
    rig_td_result result = rig_td_check_device(&plan, &device, &joint);
    std::ostringstream message;
    switch (result) {
    case RIG_TD_ERR_JOINT_COUNT_MISMATCH:
        message << "plan has " << plan.joint_count << " joints, device " << device.joint_count;
        break;
    case RIG_TD_ERR_PERIOD_MISMATCH:
        message << "plan period " << plan.period_ns << " ns, device period " << device.period_ns
                << " ns";
        break;
    case RIG_TD_ERR_LIMIT_MISMATCH:
        message << "joint " << joint + 1 << ": plan honours " << plan.accel_limit[joint]
                << " rad/s^2, device allows " << device.accel_limit[joint] << " rad/s^2";
        break;
    case RIG_TD_ERR_MODEL_MISMATCH:
        message << "plan made for robot model '" << plan.robot_model << "', device is '"
                << device.robot_model << "'";
        break;
    default:
        return "";
    }
    return message.str();
}

} // namespace rig
