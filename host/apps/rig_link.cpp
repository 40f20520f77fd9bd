// rig-link: the host client of the serial link (docs/serial-link.md). Connects to a device's
// serial port (a tty, put in raw mode, or a pty) or to a unix socket (QEMU's
// -serial unix:PATH,server=on,wait=off, or a test harness), and drives it: status, plan
// upload, arm, start, stop, hold, resume, reset, feed override, and telemetry to CSV.
// Exit status: 0 done, 1 the device refused a command (its reason printed) or ended in FAULT
// while waited on, 2 bad input or no usable answer (nothing moved on the host's account).
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"
#include "file_checks.hpp"
#include "number_text.hpp"
#include "taught_data_file.hpp"

extern "C" {
#include "rig_crc32.h"
#include "rig_link_frame.h"
#include "rig_link_messages.h"
#include "rig_link_plan.h"
#include "rig_runtime.h"
}

namespace {

enum ExitStatus { EXIT_OK = 0, EXIT_REFUSED = 1, EXIT_ERROR = 2 };

using Clock = std::chrono::steady_clock;

Clock::time_point after(double seconds)
{
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// The byte stream to the device: a serial device (raw, 8N1, no flow control) or a socket.
class Connection {
public:
    ~Connection()
    {
        if (fd_ >= 0) ::close(fd_);
    }

    bool open(const std::string &path, unsigned baud, std::string &error)
    {
        struct stat info {};
        if (::stat(path.c_str(), &info) != 0) {
            error = path + ": " + std::strerror(errno);
            return false;
        }
        return S_ISSOCK(info.st_mode) ? open_socket(path, error) : open_tty(path, baud, error);
    }

    bool send(const uint8_t *data, std::size_t length, std::string &error)
    {
        while (length > 0) {
            ssize_t n = ::write(fd_, data, length);
            if (n < 0 && errno == EINTR) continue;
            if (n < 0 && errno == EAGAIN) {
                pollfd p{fd_, POLLOUT, 0};
                ::poll(&p, 1, 100);
                continue;
            }
            if (n <= 0) {
                error = std::string("write: ") + std::strerror(errno);
                return false;
            }
            data += n;
            length -= static_cast<std::size_t>(n);
        }
        return true;
    }

    // Waits up to timeout_ms for bytes; returns how many were read, 0 on timeout, -1 on
    // an error or the end of the stream.
    long receive(uint8_t *data, std::size_t size, int timeout_ms)
    {
        pollfd p{fd_, POLLIN, 0};
        int ready = ::poll(&p, 1, timeout_ms);
        if (ready <= 0) return ready < 0 && errno != EINTR ? -1 : 0;
        ssize_t n = ::read(fd_, data, size);
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
        return n <= 0 ? -1 : static_cast<long>(n);
    }

private:
    bool open_socket(const std::string &path, std::string &error)
    {
        sockaddr_un address{};
        address.sun_family = AF_UNIX;
        if (path.size() >= sizeof address.sun_path) {
            error = path + ": socket path too long";
            return false;
        }
        std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
        fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
        if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr *>(&address), sizeof address) != 0) {
            error = path + ": connect: " + std::strerror(errno);
            return false;
        }
        return true;
    }

    bool open_tty(const std::string &path, unsigned baud, std::string &error)
    {
        fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
        if (fd_ < 0) {
            error = path + ": " + std::strerror(errno);
            return false;
        }
        termios tty{};
        if (::tcgetattr(fd_, &tty) != 0) {
            error = path + ": not a serial device (" + std::strerror(errno) + ")";
            return false;
        }
        ::cfmakeraw(&tty); // 8 data bits, no parity, no echo, no line editing
        tty.c_cflag |= CLOCAL | CREAD;
        tty.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
        speed_t speed = baud_constant(baud);
        if (speed == 0 || ::cfsetspeed(&tty, speed) != 0 || ::tcsetattr(fd_, TCSANOW, &tty) != 0) {
            error = path + ": cannot set " + std::to_string(baud) + " baud, raw";
            return false;
        }
        ::tcflush(fd_, TCIOFLUSH);
        return true;
    }

    static speed_t baud_constant(unsigned baud)
    {
        switch (baud) {
        case 9600: return B9600;
        case 19200: return B19200;
        case 38400: return B38400;
        case 57600: return B57600;
        case 115200: return B115200;
        case 230400: return B230400;
        case 460800: return B460800;
        case 921600: return B921600;
        case 1500000: return B1500000;
        case 2000000: return B2000000;
        case 3000000: return B3000000;
        default: return 0;
        }
    }

    int fd_ = -1;
};

struct TelemetryRow {
    rig_telemetry_record record;
    uint16_t joints;
};

// Keeps a telemetry frame's record. False if the frame is not a well-formed record.
bool keep_telemetry(const rig_link_frame &frame, std::vector<TelemetryRow> &rows)
{
    TelemetryRow row{};
    if (rig_link_get_telemetry(&frame, &row.record, &row.joints) != 0) return false;
    rows.push_back(row);
    return true;
}

std::string describe_refusal(const rig_link_refusal &r)
{
    auto reason = static_cast<rig_link_reason>(r.reason);
    std::string text = rig_link_reason_text(reason);
    char detail[160] = "";
    switch (reason) {
    case RIG_LINK_BAD_VERSION:
        std::snprintf(detail, sizeof detail, " (the device read version %u, speaks %u)", r.detail,
                      RIG_LINK_VERSION);
        break;
    case RIG_LINK_BAD_SEQUENCE:
        std::snprintf(detail, sizeof detail, " (the device expected %u)", r.detail);
        break;
    case RIG_LINK_WRONG_STATE:
        std::snprintf(detail, sizeof detail, " (state %s)",
                      rig_state_name(static_cast<rig_state>(r.detail)));
        break;
    case RIG_LINK_UPLOAD_OFFSET:
        std::snprintf(detail, sizeof detail, " (the device expected offset %u)", r.detail);
        break;
    case RIG_LINK_PLAN_MISMATCH: {
        auto fault = static_cast<rig_fault_reason>(r.kind);
        std::snprintf(detail, sizeof detail, ": %s", rig_fault_name(fault));
        if (fault == RIG_FAULT_PLAN_MISMATCH) {
            std::snprintf(detail + std::strlen(detail), sizeof detail - std::strlen(detail),
                          " (%s)", rig_mismatch_name(static_cast<rig_mismatch>(r.detail)));
        }
        if (r.joint != 0xFF) {
            std::snprintf(detail + std::strlen(detail), sizeof detail - std::strlen(detail),
                          ", joint %u", r.joint + 1u);
        }
        break;
    }
    case RIG_LINK_PLAN_INVALID:
        switch (r.kind) {
        case RIG_LINK_PLAN_PROBLEM_FORMAT:
            std::snprintf(detail, sizeof detail, ": byte %u: %s", r.where,
                          rig_td_result_text(static_cast<rig_td_result>(-static_cast<int>(r.detail))));
            break;
        case RIG_LINK_PLAN_PROBLEM_SAMPLE:
            std::snprintf(detail, sizeof detail, ": sample %u, joint %u: %s", r.where,
                          r.joint + 1u,
                          rig_sample_verdict_name(static_cast<rig_sample_verdict>(r.detail)));
            break;
        case RIG_LINK_PLAN_PROBLEM_CRC:
            std::snprintf(detail, sizeof detail,
                          ": the partition's bytes have CRC-32 0x%08x, not the file's", r.detail);
            break;
        case RIG_LINK_PLAN_PROBLEM_DEVICE:
            std::snprintf(detail, sizeof detail, ": it does not fit the device: %s%s",
                          rig_td_result_text(static_cast<rig_td_result>(-static_cast<int>(r.detail))),
                          r.joint != 0xFF ? " (a joint's limit)" : "");
            break;
        case RIG_LINK_PLAN_PROBLEM_EVENTS:
            std::snprintf(detail, sizeof detail,
                          ": it has %u events; the device holds %u", r.detail, r.where);
            break;
        case RIG_LINK_PLAN_PROBLEM_RESERVE:
            std::snprintf(detail, sizeof detail,
                          ": its stop reserve is %u samples (0: none); the device's FIFO holds %u",
                          r.detail, r.where);
            break;
        default:
            std::snprintf(detail, sizeof detail, ": the partition could not be read at byte %u",
                          r.where);
            break;
        }
        break;
    default: break;
    }
    return text + detail;
}

std::string describe_status(const rig_link_status &s)
{
    char text[320];
    auto fault = static_cast<rig_fault_reason>(s.fault);
    std::string fault_text = rig_fault_name(fault);
    if (fault != RIG_FAULT_NONE && s.fault_joint != 0xFF) {
        fault_text += ", joint " + std::to_string(s.fault_joint + 1);
    }
    if (fault == RIG_FAULT_PLAN_MISMATCH) {
        fault_text += std::string(" (") + rig_mismatch_name(static_cast<rig_mismatch>(s.fault_detail)) + ")";
    }
    static const char *const plan_states[] = {"none", "uploading", "checking", "valid", "invalid"};
    const char *plan = s.plan_state < 5 ? plan_states[s.plan_state] : "?";
    std::snprintf(text, sizeof text,
                  "state %s, fault %s, samples played %u, plan %s", rig_state_name(static_cast<rig_state>(s.state)),
                  fault_text.c_str(), s.samples_played, plan);
    std::string out = text;
    if (s.plan_state == RIG_LINK_PLAN_STATE_VALID) {
        std::snprintf(text, sizeof text, " (%u samples, %u bytes, CRC-32 0x%08x)", s.plan_samples,
                      s.plan_size, s.plan_crc);
        out += text;
    }
    return out + ", next sequence " + std::to_string(s.next_sequence);
}

struct Reply {
    bool refused = false;
    rig_link_status status{};
    rig_link_refusal refusal{};
};

// One connection's conversation: each command waits for its answer; telemetry frames that
// arrive meanwhile are kept when recording.
class Session {
public:
    explicit Session(Connection &connection) : connection_(connection)
    {
        rig_link_decoder_init(&decoder_);
    }

    bool recording = false;
    std::vector<TelemetryRow> telemetry;
    bool capturing = false;
    std::vector<uint8_t> capture; // every byte received, when capturing
    rig_link_status last_status{};

    // Sends a command and waits for its answer. nullopt (error set) if none came in time.
    std::optional<Reply> request(uint8_t type, const std::vector<uint8_t> &payload,
                                 double timeout_s, std::string &error)
    {
        // STATUS takes any sequence number and uses none up; every other command uses one.
        uint32_t sequence = type == RIG_LINK_CMD_STATUS ? next_sequence_ : next_sequence_++;
        rig_link_frame frame{};
        frame.version = RIG_LINK_VERSION;
        frame.type = type;
        frame.sequence = sequence;
        frame.length = static_cast<uint16_t>(payload.size());
        if (!payload.empty()) std::memcpy(frame.payload, payload.data(), payload.size());
        uint8_t wire[RIG_LINK_MAX_ENCODED];
        std::size_t n = rig_link_encode(&frame, wire, sizeof wire);
        if (n == 0 || !connection_.send(wire, n, error)) {
            if (error.empty()) error = "payload too long";
            return std::nullopt;
        }
        std::optional<rig_link_refusal> unreadable;
        auto deadline = after(timeout_s);
        rig_link_frame in{};
        while (next_frame(in, deadline, error)) {
            Reply reply;
            if (in.type == RIG_LINK_REPLY_REFUSED && rig_link_get_refusal(&in, &reply.refusal) == 0) {
                if (reply.refusal.command == 0) {
                    unreadable = reply.refusal; // bytes before ours, or ours damaged on the way
                    continue;
                }
                if (in.sequence != sequence) continue;
                reply.refused = true;
                if (reply.refusal.reason == RIG_LINK_BAD_SEQUENCE) next_sequence_ = reply.refusal.detail;
                return reply;
            }
            if (in.sequence == sequence && rig_link_get_status(&in, &reply.status) == 0) {
                last_status = reply.status;
                if (type == RIG_LINK_CMD_STATUS) next_sequence_ = reply.status.next_sequence;
                return reply;
            }
        }
        if (error.empty()) {
            error = "no answer from the device within " + rig::round_trip_text(timeout_s) + " s";
            if (unreadable) {
                error += "; it refused a frame it could not read: " + describe_refusal(*unreadable);
            }
        }
        return std::nullopt;
    }

    // Keeps reading (telemetry) for this long.
    bool listen(double seconds, std::string &error)
    {
        auto deadline = after(seconds);
        rig_link_frame in{};
        while (next_frame(in, deadline, error)) {
        }
        return error.empty();
    }

private:
    // The next frame that is not telemetry (telemetry is kept as it passes). False at the
    // deadline, or with error set if the stream failed.
    bool next_frame(rig_link_frame &frame, Clock::time_point deadline, std::string &error)
    {
        for (;;) {
            while (at_ < filled_) {
                std::size_t consumed = 0;
                rig_link_reason reason;
                uint32_t detail;
                rig_link_decode_result r = rig_link_decoder_feed(
                    &decoder_, buffer_ + at_, filled_ - at_, &consumed, &frame, &reason, &detail);
                at_ += consumed;
                if (r != RIG_LINK_DECODE_FRAME) continue; // a damaged frame from the device: skipped
                if (frame.type != RIG_LINK_TELEMETRY) return true;
                if (recording) keep_telemetry(frame, telemetry);
            }
            auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
            if (left.count() <= 0) return false;
            long n = connection_.receive(buffer_, sizeof buffer_, static_cast<int>(left.count()));
            if (n < 0) {
                error = "the connection to the device ended";
                return false;
            }
            filled_ = static_cast<std::size_t>(n);
            if (capturing) capture.insert(capture.end(), buffer_, buffer_ + filled_);
            at_ = 0;
        }
    }

    Connection &connection_;
    rig_link_decoder decoder_;
    uint8_t buffer_[4096];
    std::size_t filled_ = 0, at_ = 0;
    uint32_t next_sequence_ = 0;
};

void put_u32(std::vector<uint8_t> &out, uint32_t v)
{
    for (int i = 0; i < 4; i++) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

struct Step {
    std::string text; // as given, for messages
    std::string word;
    double value = 0;
};

const char *const plain_commands[] = {"status", "arm", "start", "stop", "hold", "resume",
                                      "reset", "disarm"};

uint8_t command_type(const std::string &word)
{
    static const uint8_t types[] = {RIG_LINK_CMD_STATUS, RIG_LINK_CMD_ARM,    RIG_LINK_CMD_START,
                                    RIG_LINK_CMD_STOP,   RIG_LINK_CMD_HOLD,   RIG_LINK_CMD_RESUME,
                                    RIG_LINK_CMD_RESET,  RIG_LINK_CMD_DISARM};
    for (std::size_t i = 0; i < std::size(plain_commands); i++) {
        if (word == plain_commands[i]) return types[i];
    }
    return 0;
}

std::optional<rig_state> state_named(const std::string &name)
{
    for (int s = RIG_STATE_IDLE; s <= RIG_STATE_HOLDING; s++) {
        if (name == rig_state_name(static_cast<rig_state>(s))) return static_cast<rig_state>(s);
    }
    return std::nullopt;
}

// "arm", "override=0.5", "wait=0.3", "until=DONE". nullopt (error set) for anything else.
std::optional<Step> parse_step(const std::string &text, std::string &error)
{
    Step step;
    step.text = text;
    std::size_t eq = text.find('=');
    step.word = text.substr(0, eq);
    if (eq == std::string::npos) {
        if (command_type(step.word) != 0) return step;
        error = "step '" + text + "': not a command (status, arm, start, stop, hold, resume, "
                "reset, disarm, override=F, wait=S, until=STATE)";
        return std::nullopt;
    }
    std::string value = text.substr(eq + 1);
    if (step.word == "until") {
        if (state_named(value)) return step;
        error = "step '" + text + "': no state named '" + value + "'";
        return std::nullopt;
    }
    char *end = nullptr;
    step.value = std::strtod(value.c_str(), &end);
    bool number = !value.empty() && end && *end == '\0';
    if (step.word == "override" && number && step.value >= 0 && step.value <= 1) return step;
    if (step.word == "wait" && number && step.value >= 0 && step.value <= 3600) return step;
    error = "step '" + text + "': " +
            (step.word == "override" ? "a fraction from 0 to 1"
             : step.word == "wait"   ? "seconds from 0 to 3600"
                                     : "not a command") +
            " expected";
    return std::nullopt;
}

struct Options {
    std::string device;
    unsigned baud = 115200;
    double timeout = 5.0;   // s, for one answer
    double until_timeout = 120.0; // s, for until=STATE
};

class Driver {
public:
    Driver(Session &session, const Options &options) : session_(session), options_(options) {}

    // Runs one command; prints its answer (an accepted one only if print_status: not each
    // chunk of an upload). EXIT_OK, EXIT_REFUSED or EXIT_ERROR. settle_s > 0: a refusal as not
    // allowed in DONE or STOPPED, which a reset gets while the device's servo still settles on
    // the plan's end (docs/runtime.md, "Reset"; some 50 ms after a stop), is asked again for
    // that long.
    int command(uint8_t type, const std::vector<uint8_t> &payload, const std::string &name,
                double timeout_s = 0, bool print_status = true, double settle_s = 0)
    {
        auto deadline = after(settle_s);
        for (;;) {
            std::string error;
            auto reply = session_.request(type, payload, timeout_s > 0 ? timeout_s : options_.timeout, error);
            if (!reply) {
                std::fprintf(stderr, "rig-link: %s: %s\n", name.c_str(), error.c_str());
                return EXIT_ERROR;
            }
            if (reply->refused) {
                const rig_link_refusal &r = reply->refusal;
                bool settling = settle_s > 0 && r.reason == RIG_LINK_WRONG_STATE &&
                                (r.detail == RIG_STATE_DONE || r.detail == RIG_STATE_STOPPED);
                if (settling && Clock::now() < deadline) {
                    if (!session_.listen(0.01, error)) {
                        std::fprintf(stderr, "rig-link: %s: %s\n", name.c_str(), error.c_str());
                        return EXIT_ERROR;
                    }
                    continue;
                }
                std::fprintf(stderr, "rig-link: %s refused: %s%s\n", name.c_str(),
                             describe_refusal(r).c_str(),
                             settling ? " (the servo did not settle in time)" : "");
                return EXIT_REFUSED;
            }
            if (print_status) std::printf("%s: %s\n", name.c_str(), describe_status(reply->status).c_str());
            return EXIT_OK;
        }
    }

    int step(const Step &step)
    {
        if (step.word == "wait") {
            std::string error;
            if (!session_.listen(step.value, error)) {
                std::fprintf(stderr, "rig-link: %s: %s\n", step.text.c_str(), error.c_str());
                return EXIT_ERROR;
            }
            return EXIT_OK;
        }
        if (step.word == "until") return until({*state_named(step.text.substr(6))}, step.text);
        if (step.word == "end") {
            return until({RIG_STATE_DONE, RIG_STATE_STOPPED, RIG_STATE_FAULT}, step.text);
        }
        if (step.word == "override") {
            std::vector<uint8_t> payload;
            auto fraction = static_cast<uint16_t>(step.value * RIG_LINK_OVERRIDE_ONE + 0.5);
            payload.push_back(static_cast<uint8_t>(fraction & 0xFF));
            payload.push_back(static_cast<uint8_t>(fraction >> 8));
            return command(RIG_LINK_CMD_FEED_OVERRIDE, payload, step.text);
        }
        if (step.word == "reset") return command(RIG_LINK_CMD_RESET, {}, step.text, 0, true, 2.0);
        return command(command_type(step.word), {}, step.text);
    }

    // Polls the status until one of the states is reached; a FAULT on the way ends the wait
    // (EXIT_REFUSED, also when FAULT is one of the states waited for).
    int until(const std::vector<rig_state> &wanted, const std::string &name)
    {
        auto deadline = after(options_.until_timeout);
        const std::size_t recorded_before = session_.telemetry.size();
        while (Clock::now() < deadline) {
            std::string error;
            auto reply = session_.request(RIG_LINK_CMD_STATUS, {}, options_.timeout, error);
            if (!reply || reply->refused) {
                std::fprintf(stderr, "rig-link: %s: %s\n", name.c_str(),
                             reply ? describe_refusal(reply->refusal).c_str() : error.c_str());
                return EXIT_ERROR;
            }
            auto state = static_cast<rig_state>(reply->status.state);
            if (state != RIG_STATE_FAULT &&
                std::find(wanted.begin(), wanted.end(), state) != wanted.end()) {
                std::printf("%s: %s\n", name.c_str(), describe_status(reply->status).c_str());
                return await_telemetry_in(state, recorded_before, name);
            }
            if (state == RIG_STATE_FAULT) {
                std::fprintf(stderr, "rig-link: %s: the device is in FAULT: %s\n", name.c_str(),
                             describe_status(reply->status).c_str());
                return EXIT_REFUSED;
            }
            if (!session_.listen(0.005, error)) {
                std::fprintf(stderr, "rig-link: %s: %s\n", name.c_str(), error.c_str());
                return EXIT_ERROR;
            }
        }
        std::fprintf(stderr, "rig-link: %s: not reached within %s s\n", name.c_str(),
                     rig::round_trip_text(options_.until_timeout).c_str());
        return EXIT_ERROR;
    }

    // While recording, the telemetry lags the status by the records still in the device's
    // ring and on the line (tens of ticks on a busy host): wait for a record in the state
    // reached, among those recorded since the step began (an earlier motion's do not count),
    // so that the recording holds where the motion ended before a later step (telemetry off)
    // stops the stream. Not an error if it does not come (the ring may have dropped it): the
    // CSV then ends earlier, and says so by its ticks.
    int await_telemetry_in(rig_state state, std::size_t recorded_before, const std::string &name)
    {
        auto deadline = after(2.0);
        std::size_t checked = recorded_before;
        auto seen = [&] {
            for (; checked < session_.telemetry.size(); checked++) {
                if (session_.telemetry[checked].record.state == state) return true;
            }
            return false;
        };
        while (session_.recording && !seen() && Clock::now() < deadline) {
            std::string error;
            if (!session_.listen(0.01, error)) {
                std::fprintf(stderr, "rig-link: %s: %s\n", name.c_str(), error.c_str());
                return EXIT_ERROR;
            }
        }
        return EXIT_OK;
    }

    int upload(const std::string &path, bool unchecked)
    {
        std::string error;
        if (!unchecked) {
            rig::TaughtData plan;
            if (!rig::read_taught_data(path, plan, error)) {
                std::fprintf(stderr, "rig-link: refused, nothing sent: %s\n", error.c_str());
                return EXIT_ERROR;
            }
        }
        std::ifstream in(path, std::ios::binary);
        std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        if (!in.good() && !in.eof()) {
            std::fprintf(stderr, "rig-link: %s: cannot read\n", path.c_str());
            return EXIT_ERROR;
        }
        std::vector<uint8_t> payload;
        put_u32(payload, static_cast<uint32_t>(bytes.size()));
        int status = command(RIG_LINK_CMD_UPLOAD_BEGIN, payload, "upload begin", 0, false);
        for (std::size_t at = 0; status == EXIT_OK && at < bytes.size(); at += RIG_LINK_CHUNK_MAX) {
            std::size_t n = std::min<std::size_t>(RIG_LINK_CHUNK_MAX, bytes.size() - at);
            payload.clear();
            put_u32(payload, static_cast<uint32_t>(at));
            payload.insert(payload.end(), bytes.begin() + static_cast<long>(at),
                           bytes.begin() + static_cast<long>(at + n));
            status = command(RIG_LINK_CMD_UPLOAD_CHUNK, payload,
                             "upload chunk at byte " + std::to_string(at), 0, false);
        }
        if (status != EXIT_OK) return status;
        payload.clear();
        put_u32(payload, rig_crc32(0, bytes.data(), bytes.size()));
        // The device checks the whole plan as stored before it answers.
        return command(RIG_LINK_CMD_UPLOAD_COMMIT, payload, "upload " + path, 120.0);
    }

private:

    Session &session_;
    const Options &options_;
};

// The telemetry as CSV: one row per tick the device recorded, values exact (17 digits).
bool write_telemetry_csv(const std::string &path, const std::vector<TelemetryRow> &rows,
                         std::string &error)
{
    return rig::write_file_atomically(path, [&](std::ostream &out) {
        int joints = rows.empty() ? 0 : rows.front().joints;
        out << "tick,state,fault,sample,saturated,rate,tau";
        for (const char *name : {"r", "u", "y", "cmd"}) {
            for (int j = 0; j < joints; j++) out << "," << name << j + 1;
        }
        out << "\n";
        for (const TelemetryRow &row : rows) {
            const rig_telemetry_record &rec = row.record;
            out << rec.tick << "," << rig_state_name(static_cast<rig_state>(rec.state)) << ","
                << rig_fault_name(static_cast<rig_fault_reason>(rec.fault)) << ","
                << rec.sample_index << "," << rec.saturated_mask << ","
                << rig::round_trip_text(static_cast<double>(rec.rate)) << ","
                << rig::round_trip_text(rig_telemetry_plan_position(&rec));
            for (const rig_pos *column : {rec.reference, rec.compensated, rec.feedback}) {
                for (int j = 0; j < joints; j++) {
                    out << "," << rig::round_trip_text(rig_pos_to_rad(column[j]));
                }
            }
            for (int j = 0; j < joints; j++) {
                out << "," << rig::round_trip_text(rig_telemetry_command(&rec, j));
            }
            out << "\n";
        }
        return static_cast<bool>(out);
    }, error);
}

// Ticks missing between the first and the last record (dropped by the device's ring when the
// link could not keep up, or lost on the way).
std::size_t missing_ticks(const std::vector<TelemetryRow> &rows)
{
    if (rows.empty()) return 0;
    std::size_t span = rows.back().record.tick - rows.front().record.tick + 1u;
    return span > rows.size() ? span - rows.size() : 0;
}

// The telemetry of a captured byte stream (QEMU's -serial file:PATH, or run --capture), as
// CSV. EXIT_REFUSED if any frame in it was damaged (the CSV still holds the good ones).
int decode_capture(const std::string &capture_path, const std::string &csv_path)
{
    std::ifstream in(capture_path, std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) {
        std::fprintf(stderr, "rig-link: %s: cannot read\n", capture_path.c_str());
        return EXIT_ERROR;
    }
    rig_link_decoder decoder;
    rig_link_decoder_init(&decoder);
    std::vector<TelemetryRow> rows;
    std::size_t others = 0, damaged = 0;
    std::string first_damage;
    for (std::size_t at = 0; at < bytes.size();) {
        std::size_t consumed = 0;
        rig_link_frame frame{};
        rig_link_reason reason;
        uint32_t detail;
        rig_link_decode_result r = rig_link_decoder_feed(&decoder, bytes.data() + at, bytes.size() - at,
                                                         &consumed, &frame, &reason, &detail);
        if (r == RIG_LINK_DECODE_REFUSED && damaged++ == 0) {
            first_damage = "; the first ends at byte " + std::to_string(at + consumed - 1) + ": " +
                           rig_link_reason_text(reason);
        }
        if (r == RIG_LINK_DECODE_FRAME && !(frame.type == RIG_LINK_TELEMETRY && keep_telemetry(frame, rows))) {
            others++;
        }
        at += consumed;
    }
    std::string error;
    if (!write_telemetry_csv(csv_path, rows, error)) {
        std::fprintf(stderr, "rig-link: %s\n", error.c_str());
        return EXIT_ERROR;
    }
    std::printf("decode: %zu telemetry records, %zu ticks missing, %zu other frames, %zu damaged%s; "
                "written to %s\n",
                rows.size(), missing_ticks(rows), others, damaged, first_damage.c_str(), csv_path.c_str());
    return damaged == 0 ? EXIT_OK : EXIT_REFUSED;
}

int link_main(int argc, char **argv)
{
    CLI::App app{"rig-link: drive a reference input generator over its serial link"};
    Options options;
    app.add_option("-p,--port", options.device,
                   "the device: a serial port or pty (/dev/ttyUSB0, /dev/pts/N) or a unix socket "
                   "(every subcommand but decode)");
    app.add_option("--baud", options.baud, "serial speed (ignored for a pty or a socket)")
        ->check(CLI::IsMember({9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600,
                                  1500000, 2000000, 3000000}));
    app.add_option("--timeout", options.timeout, "seconds to wait for each answer")
        ->check(rig::finite_range(0.01, 600.0));
    app.add_option("--until-timeout", options.until_timeout, "seconds an until=STATE step may wait")
        ->check(rig::finite_range(0.01, 36000.0));
    app.require_subcommand(1);

    std::vector<CLI::App *> simple;
    for (const char *name : plain_commands) {
        simple.push_back(app.add_subcommand(name, std::string("send ") + name + " and print the answer"));
    }
    auto *override_cmd = app.add_subcommand("override", "set the feed override (0..1 of the planned speed)");
    double fraction = 1.0;
    override_cmd->add_option("fraction", fraction, "0..1")->required()->check(rig::finite_range(0.0, 1.0));

    auto *upload_cmd = app.add_subcommand("upload", "upload a plan into the plan partition and commit it");
    std::string plan_path;
    bool unchecked = false;
    upload_cmd->add_option("plan", plan_path, "taught-data file (.rtd)")->required()->check(CLI::ExistingFile);
    upload_cmd->add_flag("--unchecked", unchecked,
                         "send the file as it is, without checking it here first (to test a device's own check)");

    auto *run_cmd = app.add_subcommand(
        "run", "over one connection, run steps in order: commands, override=F, wait=S, until=STATE");
    std::vector<std::string> step_texts;
    std::string telemetry_path;
    run_cmd->add_option("steps", step_texts, "e.g. arm start wait=0.5 hold until=HOLDING resume until=DONE")
        ->required();
    run_cmd->add_option("-t,--telemetry", telemetry_path, "record telemetry meanwhile, as CSV");
    std::string capture_path;
    run_cmd->add_option("--capture", capture_path, "save every byte received, for decode");

    auto *decode_cmd = app.add_subcommand("decode", "the telemetry of a captured byte stream, as CSV");
    std::string decode_in, decode_out;
    decode_cmd->add_option("capture", decode_in, "bytes from the device (QEMU -serial file:PATH, run --capture)")
        ->required()->check(CLI::ExistingFile);
    decode_cmd->add_option("-o,--out", decode_out, "CSV file")->required();

    auto *telemetry_cmd = app.add_subcommand("telemetry", "record telemetry to CSV");
    std::string telemetry_out;
    double seconds = 0;
    telemetry_cmd->add_option("-o,--out", telemetry_out, "CSV file")->required();
    telemetry_cmd->add_option("--seconds", seconds, "record this long (default: until DONE, STOPPED or FAULT)")
        ->check(rig::finite_range(0.0, 36000.0));

    if (auto status = rig::parse_command_line(app, argc, argv, EXIT_ERROR)) return *status;

    std::vector<Step> steps;
    std::string error;
    for (const std::string &text : step_texts) {
        auto step = parse_step(text, error);
        if (!step) {
            std::fprintf(stderr, "rig-link: %s\n", error.c_str());
            return EXIT_ERROR;
        }
        steps.push_back(*step);
    }
    std::string csv_path = run_cmd->parsed() ? telemetry_path : telemetry_out;
    if (decode_cmd->parsed()) {
        if (rig::same_file(decode_out, decode_in)) {
            std::fprintf(stderr, "rig-link: refused: %s would overwrite the capture\n", decode_out.c_str());
            return EXIT_ERROR;
        }
        return decode_capture(decode_in, decode_out);
    }
    if (run_cmd->parsed() && !telemetry_path.empty() && !capture_path.empty()) {
        // One file for both would keep only the one written last (each is written whole,
        // atomically, at the end): refuse before anything is sent.
        namespace fs = std::filesystem;
        std::error_code ec;
        const fs::path t = fs::weakly_canonical(fs::absolute(telemetry_path), ec);
        const fs::path c = fs::weakly_canonical(fs::absolute(capture_path), ec);
        if (t == c || rig::same_file(telemetry_path, capture_path)) {
            std::fprintf(stderr, "rig-link: refused: -t %s and --capture %s are one file\n",
                         telemetry_path.c_str(), capture_path.c_str());
            return EXIT_ERROR;
        }
    }
    if (options.device.empty()) {
        std::fprintf(stderr, "rig-link: --port is required\n");
        return EXIT_ERROR;
    }

    Connection connection;
    if (!connection.open(options.device, options.baud, error)) {
        std::fprintf(stderr, "rig-link: %s\n", error.c_str());
        return EXIT_ERROR;
    }
    Session session(connection);
    Driver driver(session, options);
    // Learn the sequence number the device expects (and that it answers at all).
    if (!session.request(RIG_LINK_CMD_STATUS, {}, options.timeout, error)) {
        std::fprintf(stderr, "rig-link: %s: %s\n", options.device.c_str(), error.c_str());
        return EXIT_ERROR;
    }

    for (std::size_t i = 0; i < simple.size(); i++) {
        if (simple[i]->parsed()) return driver.command(command_type(plain_commands[i]), {}, plain_commands[i]);
    }
    if (override_cmd->parsed()) {
        return driver.step(*parse_step("override=" + rig::round_trip_text(fraction), error));
    }
    if (upload_cmd->parsed()) return driver.upload(plan_path, unchecked);

    if (telemetry_cmd->parsed()) {
        steps.clear();
        steps.push_back(seconds > 0 ? *parse_step("wait=" + rig::round_trip_text(seconds), error)
                                    : Step{"until the motion ends", "end", 0});
    }
    int status = EXIT_OK;
    session.capturing = !capture_path.empty();
    if (!csv_path.empty()) {
        session.recording = true;
        status = driver.command(RIG_LINK_CMD_TELEMETRY, {1}, "telemetry on");
    }
    for (std::size_t i = 0; status == EXIT_OK && i < steps.size(); i++) {
        status = driver.step(steps[i]);
    }
    if (!csv_path.empty()) {
        int off = driver.command(RIG_LINK_CMD_TELEMETRY, {0}, "telemetry off");
        if (status == EXIT_OK) status = off;
        if (!write_telemetry_csv(csv_path, session.telemetry, error)) {
            std::fprintf(stderr, "rig-link: %s\n", error.c_str());
            return EXIT_ERROR;
        }
        std::printf("telemetry: %zu records, %zu ticks missing, written to %s\n",
                    session.telemetry.size(), missing_ticks(session.telemetry), csv_path.c_str());
    }
    if (session.capturing) {
        bool written = rig::write_file_atomically(capture_path, [&](std::ostream &out) {
            out.write(reinterpret_cast<const char *>(session.capture.data()),
                      static_cast<std::streamsize>(session.capture.size()));
            return static_cast<bool>(out);
        }, error);
        if (!written) {
            std::fprintf(stderr, "rig-link: %s\n", error.c_str());
            return EXIT_ERROR;
        }
    }
    return status;
}

} // namespace

int main(int argc, char **argv)
{
    return rig::run_tool("rig-link", EXIT_ERROR, [&] { return link_main(argc, argv); });
}
