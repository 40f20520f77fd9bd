#ifndef RIG_DEVICE_RECORD_H
#define RIG_DEVICE_RECORD_H

/* The device record: what a generator needs to know of its machine, as bytes in its own flash
 * partition (rig_stm32f4_layout.h), apart from the firmware and the plan, so each is flashed
 * on its own. The host writes it from a device file (rig-image), the firmware reads it at
 * boot: one codec for both, here. Layout (little-endian, every field at a fixed place given
 * its joint count; docs/firmware.md):
 *   magic "RIGDEV\0\1", u16 version, u16 hal, u32 length (bytes, the CRC included),
 *   u32 flags, the device configuration (rig_device_config; after each joint's fields the
 *   tick's compensator coefficients, 6 float32, designed by the writer), the back-end's section: the
 *   simulated servo (rig_sim_config, hal = RIG_RECORD_HAL_SIM) or the CANopen master
 *   (rig_can_master_config, hal = RIG_RECORD_HAL_CAN; none for DAC), u32 CRC-32 of every byte
 *   before it. */

#include <stddef.h>
#include <stdint.h>

#include "rig_can_master.h"
#include "rig_device_config.h"
#include "rig_sim_hal.h"

/* 2: the compensator's coefficients designed on the host, in the record */
#define RIG_DEVICE_RECORD_VERSION 2u
#define RIG_DEVICE_RECORD_MAX_SIZE 2048u

typedef enum rig_record_hal {
    RIG_RECORD_HAL_SIM = 1, /* the simulated PI servo of eq. (4) inside the generator */
    RIG_RECORD_HAL_DAC = 2, /* analogue velocity commands and encoders (drivers/) */
    RIG_RECORD_HAL_CAN = 3  /* CiA 402 drives on bxCAN */
} rig_record_hal;

/* Flag: arm and start the plan at boot, without a host. For the emulator test and bench
 * demonstrations only: a cell starts motion from its host (docs/serial-link.md). */
#define RIG_RECORD_FLAG_AUTOSTART 1u

typedef struct rig_device_record {
    rig_record_hal hal;
    uint32_t flags;
    rig_device_config device;
    /* The tick's compensator for each joint, as designed from device when the record was
     * written (rig_device_config_design): a generator runs them without designing. */
    rig_compensator_coefficients compensator[RIG_MAX_JOINTS];
    union { /* the back-end's section: one record is for one back-end */
        rig_sim_config sim;        /* hal == RIG_RECORD_HAL_SIM */
        rig_can_master_config can; /* hal == RIG_RECORD_HAL_CAN; its period_us is the
                                    * device's period, which must be whole microseconds, its
                                    * axis_count the joint count */
    };
} rig_device_record;

typedef enum rig_record_result {
    RIG_RECORD_OK = 0,
    RIG_RECORD_ERR_SPACE = -1,     /* the buffer cannot hold the record */
    RIG_RECORD_ERR_MAGIC = -2,     /* no record here (an erased partition, or another thing) */
    RIG_RECORD_ERR_VERSION = -3,
    RIG_RECORD_ERR_LENGTH = -4,    /* the length field disagrees with the joint count */
    RIG_RECORD_ERR_CRC = -5,
    RIG_RECORD_ERR_FIELD = -6      /* a value no generator can use: see error_field */
} rig_record_result;

/* Encodes, with the compensator designed from record->device (its compensator[] is not read)
 * and, for the CANopen master, each drive's quick stop deceleration from its joint's
 * accel_limit (rig_can_quick_stop_decel; can.axis[].quick_stop_decel is not read); returns
 * the record's length in bytes, or RIG_RECORD_ERR_SPACE/FIELD (FIELD for a device
 * rig_device_config_check refuses). The host's: it designs in double, with libm. */
int32_t rig_device_record_write(const rig_device_record *record, uint8_t *out, size_t size);

/* Where a record is wrong: the field (rig_device_config_check's names, or "hal", "flags",
 * "sim") and the joint (0-based, -1 for the device as a whole). */
typedef struct rig_record_error {
    const char *field;
    int joint;
} rig_record_error;

/* Decodes and checks a record that starts at bytes (size: what may be read): the layout, the
 * CRC, rig_device_config_explain_designed (the values, and the coefficients usable), and the back-end's section decoded (for the CANopen master,
 * field "period_ns" when the period is not whole microseconds, "can" or "node_id" for a value
 * wider than its field). What every reader needs; the back-end's own checks are apart, so
 * that an image links only its own back-end's (stm32f4_backend.h). */
rig_record_result rig_device_record_decode(const uint8_t *bytes, size_t size,
                                           rig_device_record *record, rig_record_error *error);

/* The back-end's own checks of a decoded record: rig_sim_init's (field "sim", with the joint)
 * or rig_can_master_config_check's (field "can"). */
rig_record_result rig_device_record_check_backend(const rig_device_record *record,
                                                  rig_record_error *error);

/* Both, and then what only the host can check: that the coefficients are the design of the
 * record's own gains, bit for bit (field "compensator_coefficients", with the joint), and each
 * drive's quick stop deceleration its joint's accel_limit's (field "quick_stop_decel", with
 * the joint). What rig-image runs on the record it wrote. */
rig_record_result rig_device_record_read(const uint8_t *bytes, size_t size,
                                         rig_device_record *record, rig_record_error *error);

const char *rig_record_result_name(rig_record_result result);

#endif
