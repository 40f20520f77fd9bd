#ifndef RIG_HAL_H
#define RIG_HAL_H

/* The HAL: the only thing the runtime knows about hardware. A back-end is a const table of
 * functions and a context pointer; each function returns 0 or a negative rig_hal_error.
 *
 * Once per tick the runtime calls read_feedback (the joint positions as of this tick), then
 * write_command (what to hold until the next tick). Time passes between the two calls of
 * consecutive ticks: a simulated back-end advances its plant there, a real one does nothing. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_joints.h"
#include "rig_position.h"

typedef enum rig_output_mode {
    /* The drive closes position and velocity loops (CiA 402 cyclic synchronous position):
     * the runtime sends the compensated reference u every tick. */
    RIG_OUTPUT_POSITION = 0,
    /* The paper's set-up: the runtime closes the position loop, w = Kp (u - theta), and
     * sends w as a voltage; the servo amplifier closes the velocity loop. */
    RIG_OUTPUT_VELOCITY = 1
} rig_output_mode;

typedef enum rig_hal_error {
    RIG_HAL_OK = 0,
    RIG_HAL_ERR_IO = -1,        /* the transport failed (socket, DAQ device) */
    RIG_HAL_ERR_BUSY = -2,      /* try again next tick (a full transmit queue) */
    RIG_HAL_ERR_ARGUMENT = -3,
    RIG_HAL_ERR_DRIVE = -4      /* a drive reports a fault: see rig_hal_feedback.drive_fault */
} rig_hal_error;

/* A stop a back-end asks the runtime for, by its IEC 60204-1 category (docs/runtime.md):
 *   - category 0, the safe command at once: a drive_fault_mask bit (the drive cannot be
 *     trusted, e.g. it is in FAULT), or an error return (the transport failed);
 *   - category 1, a controlled stop along the path within the limits, then the safe command:
 *     stop = RIG_HAL_STOP_CONTROLLED, for a drive that reports an error while it still
 *     follows its command (a CiA 402 EMCY error with the drive enabled). The runtime takes
 *     it as RIG_FAULT_DRIVE_ERROR, and goes on sending the stop's command.
 * The back-end sets these in read_feedback only (the tick context), from its own state; the
 * runtime reads them once, right after the call. No other context writes them. */
typedef enum rig_hal_stop {
    RIG_HAL_STOP_NONE = 0,
    RIG_HAL_STOP_CONTROLLED = 1 /* category 1 */
} rig_hal_stop;

typedef struct rig_hal_feedback {
    /* As measured, in the tick's fixed point (rig_position.h: rig_pos_from_rad for a back-end
     * that works in double). A joint whose reading is not a number is not fresh. */
    rig_pos position[RIG_MAX_JOINTS];
    uint32_t fresh_mask;             /* bit j: joint j's position is new this tick */
    uint32_t drive_fault_mask;       /* bit j: joint j's drive reports a fault (category 0) */
    uint32_t drive_fault_code[RIG_MAX_JOINTS]; /* back-end specific (e.g. CiA 402 error code) */
    uint8_t stop;                    /* rig_hal_stop: a stop the back-end asks for */
    int8_t stop_joint;               /* with stop: the joint it is for, -1 for none */
    uint32_t stop_code;              /* with stop: back-end specific, as drive_fault_code */
} rig_hal_feedback;

typedef struct rig_hal_command {
    rig_output_mode mode;
    rig_pos position[RIG_MAX_JOINTS]; /* RIG_OUTPUT_POSITION, fixed point (rig_position.h) */
    float volts[RIG_MAX_JOINTS];     /* V, RIG_OUTPUT_VELOCITY, already within the bound */
    /* Set with the safe command of a category 0 stop: a back-end whose drives have a stop of
     * their own applies it (CiA 402: quick stop, the drive's ramp 0x6085 and option 0x605A)
     * and keeps each target where it was last sent, so the target never steps; one without
     * (the simulated plant, 0 V on a DAC) takes the command as it is. */
    bool halt;
} rig_hal_command;

typedef struct rig_hal_ops {
    int (*read_feedback)(void *context, rig_hal_feedback *feedback);
    int (*write_command)(void *context, const rig_hal_command *command);
} rig_hal_ops;

/* Optional: the digital outputs a plan's events switch (taught data version 3: a G-code
 * program's M3/M5 for a glue gun or torch, M7/M8/M9, docs/gcode.md). set_output is called from
 * the tick when playback passes an event's sample, and once for every output still on when
 * the plan ends (DONE, STOPPED, FAULT): output 0 to 15, on or off, and the event's value (the
 * program's S, else 0). It must not block: a GPIO write on the firmware, a Comedi digital
 * output, a CiA 401 digital output object (0x6200) or a CiA 402 digital output (0x60FE) on
 * CAN, queued like the position commands. A back-end without outputs leaves `outputs` NULL:
 * the runtime then only records the outputs' state in its telemetry. */
typedef struct rig_hal_output_ops {
    int (*set_output)(void *context, uint16_t output, bool on, double value);
} rig_hal_output_ops;

typedef struct rig_hal {
    const rig_hal_ops *ops;
    void *context;
    const rig_hal_output_ops *outputs; /* NULL: no outputs */
} rig_hal;

#endif
