// libFuzzer target: the device file (host/common/device_file.cpp). Any bytes are read as a
// device file through load_device_file itself, from an in-memory file (memfd), so the target
// sees exactly what rig-play, rig-simulate and rig-image read. Every input must end as a
// device or as a refusal that names the file, never as a crash, an exception or a sanitizer
// report; a device it accepts must pass the firmware's own check (rig_device_config_check)
// and set up the simulated servo and the runtime on it as rig-play does (their refusals are
// rig-play's to report; what must not happen is a crash or undefined behaviour there).

#include "device_file.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

// One in-memory file for every input, named by its /proc path.
struct MemoryFile {
    int fd = memfd_create("fuzz_device.toml", 0);
    std::string path = "/proc/self/fd/" + std::to_string(fd);

    void hold(const std::uint8_t *data, std::size_t size) {
        if (fd < 0 || ftruncate(fd, 0) != 0 ||
            pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)) {
            std::perror("fuzz_device_file: memfd");
            std::abort();
        }
    }
};

void fail(const char *what, const std::string &detail) {
    std::fprintf(stderr, "fuzz_device_file: %s: %s\n", what, detail.c_str());
    std::abort();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
    static MemoryFile file;
    file.hold(data, size);
    std::string error;
    const std::optional<rig::DeviceFile> device = rig::load_device_file(file.path, error);
    if (!device) {
        if (error.rfind(file.path, 0) != 0)
            fail("a refusal that does not name the file", error);
        return 0;
    }
    if (!error.empty())
        fail("a device read with an error", error);
    int joint = -1;
    const char *field = nullptr;
    if (rig_device_config_check(&device->device, &joint, &field) != 0)
        fail("an accepted device the firmware refuses", field ? field : "?");
    double start[RIG_MAX_JOINTS] = {};
    rig_sim_config sim = rig::make_sim_config(device.value(), start);
    static rig_sim plant;
    static rig_runtime runtime;
    if (rig_sim_init(&plant, &sim, nullptr) == 0)
        (void)rig_runtime_init(&runtime, &device->device, rig_sim_hal(&plant));
    return 0;
}
