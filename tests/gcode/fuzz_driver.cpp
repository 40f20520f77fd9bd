// Runs the G-code fuzz entry point without libFuzzer (any compiler): every file given on the
// command line, then a fixed-seed series of mutations of them (bytes flipped, inserted,
// deleted, lines duplicated), so `ctest -L fuzz` exercises the reader in every build. The
// entry point aborts on anything it must never see; this prints how many inputs it ran.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size);

namespace {

int run(const std::string &input) {
    return LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t *>(input.data()), input.size());
}

std::string mutate(std::string s, std::mt19937 &rng) {
    static const char pieces[] = "GXYZFPMSTNgxyz0123456789.-+ ()[];#%/\n\t\r\x80";
    std::uniform_int_distribution<int> what(0, 4);
    const auto at = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n)(rng); };
    for (int edits = 1 + what(rng); edits > 0; --edits) {
        switch (what(rng)) {
        case 0:
            if (!s.empty()) s[at(s.size() - 1)] ^= static_cast<char>(1u << at(7));
            break;
        case 1: s.insert(at(s.size()), 1, pieces[at(sizeof pieces - 2)]); break;
        case 2:
            if (!s.empty()) s.erase(at(s.size() - 1), 1 + at(3));
            break;
        case 3: {
            const std::size_t a = at(s.size()), b = s.find('\n', a);
            s.insert(at(s.size()), s.substr(a, b == std::string::npos ? b : b - a + 1));
            break;
        }
        default: s.insert(at(s.size()), std::to_string(std::uniform_int_distribution<int>(-99999, 99999)(rng))); break;
        }
    }
    return s;
}

} // namespace

int main(int argc, char **argv) {
    std::vector<std::string> corpus;
    for (int i = 1; i < argc; ++i) {
        std::ifstream file(argv[i], std::ios::binary);
        if (!file) {
            std::fprintf(stderr, "fuzz_driver: cannot read %s\n", argv[i]);
            return 1;
        }
        corpus.emplace_back(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
    }
    if (corpus.empty()) {
        std::fprintf(stderr, "usage: fuzz_driver PROGRAM...\n");
        return 1;
    }
    const unsigned seed = 20030101;
    std::mt19937 rng(seed);
    std::size_t runs = 0;
    for (const std::string &input : corpus)
        runs += run(input) == 0;
    for (int k = 0; k < 1000; ++k)
        runs += run(mutate(corpus[static_cast<std::size_t>(k) % corpus.size()], rng)) == 0;
    std::printf("fuzz_driver: seed %u, %zu inputs read without a fault\n", seed, runs);
    return runs == corpus.size() + 1000 ? 0 : 1;
}
