#pragma once
// The input of a program-driven fuzz target (fuzz_can_master, fuzz_link), read as operations
// and their arguments: bytes in order, 0 once the input is used up (so every input is a
// complete program, however the fuzzer cuts it).

#include <cstddef>
#include <cstdint>

namespace rig::fuzz {

struct Program {
    const std::uint8_t *data;
    std::size_t size, at = 0;
    bool more() const { return at < size; }
    std::uint8_t byte() { return at < size ? data[at++] : 0; }
    std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | byte() << 8); }
    std::uint32_t u32() { return u16() | static_cast<std::uint32_t>(u16()) << 16; }
};

} // namespace rig::fuzz
