#ifndef RIG_CRC32_H
#define RIG_CRC32_H

#include <stddef.h>
#include <stdint.h>

/* CRC-32 as in zlib, PNG and Ethernet (reflected polynomial 0xEDB88320, initial value and
 * final XOR 0xFFFFFFFF). Incremental: start with crc = 0, pass the previous result back in.
 * rig_crc32(0, "123456789", 9) == 0xCBF43926. */
uint32_t rig_crc32(uint32_t crc, const uint8_t *data, size_t length);

#endif
