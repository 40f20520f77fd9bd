// link_harness: a reference input generator on Linux for the link's end-to-end test. The
// firmware's runtime ticks in real time (the Linux port's loop) against the simulated servos
// of a device file, and the firmware's link server serves a pty or a unix socket, with a
// file as its plan partition: what the STM32 image does with its USART and flash, through the
// same server. Runs until SIGINT or SIGTERM.
//
//   link_harness --device D.toml --start-at PLAN.rtd --store part.bin --pty NAME_FILE
//   link_harness ... --socket PATH
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>

#include <fcntl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "device_file.hpp"
#include "taught_data_file.hpp"

extern "C" {
#include "rig_link_server.h"
#include "rig_linux_loop.h"
#include "rig_sim_hal.h"
}

namespace {

volatile std::sig_atomic_t stop_requested = 0;
void on_signal(int) { stop_requested = 1; }

// The byte stream: a pty's master side, or one accepted client of a listening unix socket
// (the next client is accepted when one leaves, as QEMU's server=on socket does).
struct Stream {
    int master = -1; // pty
    int slave = -1;  // held open so that the master reads no EIO while no client has it
    int listener = -1;
    int client = -1;

    int fd() const { return master >= 0 ? master : client; }
};

void drop_client(Stream &s)
{
    if (s.client >= 0) ::close(s.client);
    s.client = -1;
}

size_t stream_read(void *context, uint8_t *data, size_t size)
{
    auto &s = *static_cast<Stream *>(context);
    if (s.listener >= 0 && s.client < 0) {
        s.client = ::accept4(s.listener, nullptr, nullptr, SOCK_NONBLOCK);
        if (s.client < 0) return 0;
    }
    ssize_t n = ::read(s.fd(), data, size);
    if (n == 0 && s.listener >= 0) drop_client(s); // the client left
    return n > 0 ? static_cast<size_t>(n) : 0;
}

size_t stream_write(void *context, const uint8_t *data, size_t size)
{
    auto &s = *static_cast<Stream *>(context);
    if (s.fd() < 0) return size; // nobody connected: the bytes go nowhere, as on a bare USART
    ssize_t n = ::send(s.fd(), data, size, MSG_NOSIGNAL);
    if (n < 0 && errno == ENOTSOCK) n = ::write(s.fd(), data, size);
    if (n < 0 && errno != EAGAIN && s.listener >= 0) {
        drop_client(s);
        return size;
    }
    return n > 0 ? static_cast<size_t>(n) : 0;
}

bool open_pty(Stream &s, const std::string &name_file, std::string &error)
{
    s.master = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (s.master < 0 || ::grantpt(s.master) != 0 || ::unlockpt(s.master) != 0) {
        error = std::string("posix_openpt: ") + std::strerror(errno);
        return false;
    }
    const char *name = ::ptsname(s.master);
    s.slave = ::open(name, O_RDWR | O_NOCTTY);
    termios tty{};
    if (s.slave < 0 || ::tcgetattr(s.slave, &tty) != 0) {
        error = std::string(name) + ": " + std::strerror(errno);
        return false;
    }
    ::cfmakeraw(&tty); // before any client: no echo of the device's bytes back to it
    ::tcsetattr(s.slave, TCSANOW, &tty);
    std::string partial = name_file + ".partial";
    std::ofstream(partial) << name << "\n";
    return ::rename(partial.c_str(), name_file.c_str()) == 0;
}

bool open_socket(Stream &s, const std::string &path, std::string &error)
{
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    if (path.size() >= sizeof address.sun_path) {
        error = path + ": too long for a socket path";
        return false;
    }
    std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
    ::unlink(path.c_str());
    s.listener = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK, 0);
    if (s.listener < 0 || ::bind(s.listener, reinterpret_cast<sockaddr *>(&address), sizeof address) != 0 ||
        ::listen(s.listener, 1) != 0) {
        error = path + ": " + std::strerror(errno);
        return false;
    }
    return true;
}

// The plan partition: a file of fixed capacity; erased means 0xFF, as flash.
struct FileStore {
    int fd = -1;
    uint32_t capacity = 0;
};

int store_erase(void *context)
{
    auto &f = *static_cast<FileStore *>(context);
    static const std::string erased(4096, '\xFF');
    for (uint32_t at = 0; at < f.capacity; at += 4096) {
        size_t n = std::min<uint32_t>(4096, f.capacity - at);
        if (::pwrite(f.fd, erased.data(), n, at) != static_cast<ssize_t>(n)) return -1;
    }
    return 0;
}

int store_write(void *context, uint32_t offset, const uint8_t *data, uint32_t size)
{
    auto &f = *static_cast<FileStore *>(context);
    return ::pwrite(f.fd, data, size, offset) == static_cast<ssize_t>(size) ? 0 : -1;
}

int store_read(void *context, uint32_t offset, uint8_t *data, uint32_t size)
{
    auto &f = *static_cast<FileStore *>(context);
    return ::pread(f.fd, data, size, offset) == static_cast<ssize_t>(size) ? 0 : -1;
}

struct Harness {
    rig_link_server server;
};

bool after_tick(rig_runtime *, void *context)
{
    auto &h = *static_cast<Harness *>(context);
    // The main loop's share of a period: a few polls, so that replies, the feed and the
    // telemetry keep up with the tick.
    for (int k = 0; k < 8; k++) rig_link_server_poll(&h.server);
    return !stop_requested;
}

bool before_tick(rig_runtime *, void *) { return !stop_requested; }

} // namespace

int main(int argc, char **argv)
{
    CLI::App app{"link_harness: the runtime on simulated servos, served over the serial link"};
    std::string device_path, start_path, store_path, pty_file, socket_path;
    uint32_t store_bytes = 1u << 20;
    app.add_option("--device", device_path, "device file (TOML)")->required()->check(CLI::ExistingFile);
    app.add_option("--start-at", start_path, "a plan whose first sample the simulated joints start at")
        ->required()->check(CLI::ExistingFile);
    app.add_option("--store", store_path, "file that holds the plan partition")->required();
    app.add_option("--store-bytes", store_bytes, "the partition's capacity");
    auto *pty = app.add_option("--pty", pty_file, "serve a new pty; write its name into this file");
    auto *sock = app.add_option("--socket", socket_path, "serve a unix socket at this path");
    pty->excludes(sock);
    CLI11_PARSE(app, argc, argv);
    if (pty_file.empty() == socket_path.empty()) {
        std::fprintf(stderr, "link_harness: give --pty or --socket\n");
        return 2;
    }

    std::string error;
    auto device = rig::load_device_file(device_path, error);
    rig::TaughtData start_plan;
    if (!device || !rig::read_taught_data(start_path, start_plan, error)) {
        std::fprintf(stderr, "link_harness: %s\n", error.c_str());
        return 2;
    }
    rig_sim_config sim_config = rig::make_sim_config(*device, start_plan.sample(0));
    auto sim = std::make_unique<rig_sim>();
    auto rt = std::make_unique<rig_runtime>();
    if (rig_sim_init(sim.get(), &sim_config, nullptr) != 0 ||
        rig_runtime_init(rt.get(), &device->device, rig_sim_hal(sim.get())) != RIG_OK) {
        std::fprintf(stderr, "link_harness: the device file does not make a runtime\n");
        return 2;
    }

    Stream stream;
    if (!(pty_file.empty() ? open_socket(stream, socket_path, error) : open_pty(stream, pty_file, error))) {
        std::fprintf(stderr, "link_harness: %s\n", error.c_str());
        return 2;
    }
    FileStore store;
    store.capacity = store_bytes;
    store.fd = ::open(store_path.c_str(), O_RDWR | O_CREAT, 0644);
    if (store.fd < 0 || ::ftruncate(store.fd, store_bytes) != 0) {
        std::fprintf(stderr, "link_harness: %s: %s\n", store_path.c_str(), std::strerror(errno));
        return 2;
    }

    auto harness = std::make_unique<Harness>();
    rig_link_io io{stream_read, stream_write, nullptr, nullptr, &stream};
    rig_link_store link_store{store.capacity, store_erase, store_write, store_read, &store};
    rig_link_server_init(&harness->server, rt.get(), &io, &link_store);

    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    for (int signal : {SIGINT, SIGTERM}) sigaction(signal, &action, nullptr);

    rig_linux_loop loop{};
    loop.rt = rt.get();
    loop.as_fast_as_possible = false;
    loop.before_tick = before_tick;
    loop.after_tick = after_tick;
    loop.context = harness.get();
    rig_linux_loop_stats stats{};
    int status = rig_linux_run(&loop, &stats);
    std::printf("link_harness: %llu ticks, %llu overruns, final state %s\n",
                static_cast<unsigned long long>(stats.ticks),
                static_cast<unsigned long long>(stats.overruns), rig_state_name(rig_runtime_state(rt.get())));
    if (!socket_path.empty()) ::unlink(socket_path.c_str());
    return status == 0 ? 0 : 1;
}
