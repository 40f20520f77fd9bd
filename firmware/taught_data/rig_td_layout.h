#ifndef RIG_TD_LAYOUT_H
#define RIG_TD_LAYOUT_H

/* Field offsets of the taught-data header (docs/taught-data-format.md) and the
 * little-endian codecs shared by the reader and the writer. Internal to taught_data/. */

#include <stddef.h>
#include <stdint.h>

#include "rig_taught_data.h"

enum {
    RIG_TD_OFF_MAGIC = 0,
    RIG_TD_OFF_VERSION = 8,
    RIG_TD_OFF_HEADER_SIZE = 10,
    RIG_TD_OFF_JOINT_COUNT = 12,
    RIG_TD_OFF_ENCODING = 14,
    RIG_TD_OFF_PERIOD = 16,
    RIG_TD_OFF_SAMPLE_COUNT = 20,
    RIG_TD_OFF_RESERVED_A = 24, /* version 1: 8 bytes, zero */
    RIG_TD_OFF_STOP_SAMPLES = 24, /* version 2: u32 */
    RIG_TD_OFF_BLOCK_SAMPLES = 28, /* version 2: u32 */
    RIG_TD_OFF_ACCEL_LIMIT = 32, /* RIG_TD_JOINT_SLOTS x f64 */
    RIG_TD_OFF_ROBOT_MODEL = 96,
    RIG_TD_OFF_PLANNER = 128,
    RIG_TD_OFF_RESERVED_B = 160, /* versions 1, 2: 28 bytes, zero */
    RIG_TD_OFF_EVENT_COUNT = 160, /* version 3: u32 */
    RIG_TD_OFF_RESERVED_C = 164, /* version 3: 24 bytes, zero */
    RIG_TD_OFF_HEADER_CRC = 188
};

void rig_td_put_u16(uint8_t *p, uint16_t v);
void rig_td_put_u32(uint8_t *p, uint32_t v);
void rig_td_put_f64(uint8_t *p, double v);
uint16_t rig_td_get_u16(const uint8_t *p);
uint32_t rig_td_get_u32(const uint8_t *p);
double rig_td_get_f64(const uint8_t *p);

/* True for the format versions this code reads and writes (1, 2 and 3). */
int rig_td_version_known(uint16_t version);

/* The checks every header must pass, for the reader and the writer alike. On failure
 * *field names the offending field and *offset its byte offset. */
rig_td_result rig_td_validate_header(const rig_td_header *header, const char **field,
                                     uint32_t *offset);

void rig_td_encode_header(const rig_td_header *header, uint8_t out[RIG_TD_HEADER_SIZE]);

/* Version 2: the running CRC-32 a block's CRC starts from, the CRC of its index as a u32
 * little-endian, so that block b's CRC is CRC-32(u32le(b) || sample bytes of block b) and a
 * block read in another place (swapped, repeated, one dropped before it) fails there. */
uint32_t rig_td_block_crc_start(uint32_t block_index);

/* The running CRC-32 the trailer starts from, over the encoded header: version 2, bytes 0 to
 * 187 (all but header_crc); version 1, all 192 bytes. A CRC run on through the header's own
 * CRC ends in the residue whatever the header says, so only without header_crc does the
 * trailer bind the header to the samples. The sample bytes follow (not the block CRCs). */
uint32_t rig_td_trailer_crc_start(uint16_t format_version,
                                  const uint8_t header[RIG_TD_HEADER_SIZE]);

/* Version 3: the running CRC-32 an event record's CRC starts from, the CRC of its index as a
 * u32 little-endian (as for a block), so that a record read in another place fails there. */
#define rig_td_event_crc_start rig_td_block_crc_start

/* Version 3: an event record's 16 data bytes, and their checks for the reader and the writer
 * alike (previous_sample: the sample of the event before it, 0 for the first). On failure
 * *field names the offending field and *at its offset within the record. */
void rig_td_encode_event(const rig_td_event *event, uint8_t out[RIG_TD_EVENT_DATA_SIZE]);
void rig_td_decode_event(const uint8_t in[RIG_TD_EVENT_DATA_SIZE], rig_td_event *event);
rig_td_result rig_td_validate_event(const uint8_t in[RIG_TD_EVENT_DATA_SIZE],
                                    const rig_td_header *header, uint32_t previous_sample,
                                    const char **field, uint32_t *at);

#endif
