#include "rig_crc32.h"

/* Bitwise: the reader sees each byte once, and a 1 KiB table would cost more flash than the
 * time it saves at the rates taught data arrives (a few kB/s). */
uint32_t rig_crc32(uint32_t crc, const uint8_t *data, size_t length)
{
    crc = ~crc;
    for (size_t i = 0; i < length; i++) {
        crc ^= data[i];
        for (int bit = 0; bit < 8; bit++) {
            uint32_t mask = (uint32_t)(-(int32_t)(crc & 1u));
            crc = (crc >> 1) ^ (0xEDB88320u & mask);
        }
    }
    return ~crc;
}
