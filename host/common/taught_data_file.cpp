#include "taught_data_file.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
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
        }
        message << ")";
    }
    message << ": " << rig_td_result_text(reader.error);
    return message.str();
}

} // namespace

bool read_taught_data(const std::string &path, TaughtData &out, std::string &error)
{
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        error = path + ": cannot open for reading";
        return false;
    }
    rig_td_reader reader;
    rig_td_reader_init(&reader);
    out = TaughtData{};
    std::vector<char> chunk(64 * 1024);
    rig_td_result result = RIG_TD_NEED_MORE;
    while (result >= 0 && file) {
        file.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        std::size_t length = static_cast<std::size_t>(file.gcount());
        const auto *bytes = reinterpret_cast<const uint8_t *>(chunk.data());
        std::size_t at = 0;
        while (at < length) {
            std::size_t used = 0;
            result = rig_td_reader_feed(&reader, bytes + at, length - at, &used);
            at += used;
            if (result < 0) break;
            if (result == RIG_TD_HEADER) {
                out.header = reader.header;
                // Trust the header's counts for memory only as far as the file's size backs them.
                std::error_code ec;
                auto size = std::filesystem::file_size(path, ec);
                if (!ec && size == rig_td_file_size(&reader.header)) {
                    out.positions.reserve(std::size_t(reader.header.sample_count) *
                                          reader.header.joint_count);
                }
            } else if (result == RIG_TD_SAMPLE) {
                out.positions.insert(out.positions.end(), reader.sample,
                                     reader.sample + reader.header.joint_count);
            }
        }
    }
    if (result >= 0) result = rig_td_reader_finish(&reader);
    if (result != RIG_TD_COMPLETE) {
        error = describe_read_error(path, reader);
        out = TaughtData{};
        return false;
    }
    return true;
}

bool encode_taught_data(const TaughtData &data, std::vector<uint8_t> &bytes, std::string &error)
{
    if (data.positions.size() != data.samples() * data.joints()) {
        error = std::to_string(data.positions.size()) + " positions given for " +
                std::to_string(data.samples()) + " samples of " + std::to_string(data.joints()) +
                " joints";
        return false;
    }
    rig_td_writer writer;
    bytes.assign(static_cast<std::size_t>(rig_td_file_size(&data.header)), 0);
    rig_td_result result = rig_td_writer_begin(&writer, &data.header, bytes.data());
    if (result != RIG_TD_HEADER) {
        error = std::string("header refused: ") + rig_td_result_text(result);
        return false;
    }
    std::size_t at = RIG_TD_HEADER_SIZE;
    for (std::size_t k = 0; k < data.samples(); k++) {
        result = rig_td_writer_sample(&writer, data.sample(k), bytes.data() + at);
        if (result != RIG_TD_SAMPLE) {
            error = "sample " + std::to_string(k) + " refused: " + rig_td_result_text(result);
            return false;
        }
        at += rig_td_sample_size(data.header.joint_count);
    }
    rig_td_writer_end(&writer, bytes.data() + at);
    return true;
}

bool write_taught_data(const std::string &path, const TaughtData &data, std::string &error)
{
    std::vector<uint8_t> bytes;
    if (!encode_taught_data(data, bytes, error)) {
        error = path + ": " + error;
        return false;
    }
    // Write beside the target and rename, so a reader never sees half a file.
    std::string temporary = path + ".partial";
    {
        std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
        file.write(reinterpret_cast<const char *>(bytes.data()),
                   static_cast<std::streamsize>(bytes.size()));
        if (!file) {
            error = temporary + ": cannot write";
            return false;
        }
    }
    if (std::rename(temporary.c_str(), path.c_str()) != 0) {
        error = path + ": cannot rename " + temporary + " into place";
        return false;
    }
    return true;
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
