#ifndef RIG_TELEMETRY_H
#define RIG_TELEMETRY_H

/* Per-tick records in a fixed-size ring. The tick writes, the port drains (between ticks, or
 * from a lower-priority context on a single-producer single-consumer basis). When the port
 * falls behind, new records are dropped and counted: the tick never waits. */

#include <stdint.h>

#include "rig_joints.h"
#include "rig_position.h"

/* Records the ring holds: a power of two, a build option (the Cortex-M image keeps few: its
 * main loop drains the ring between ticks). */
#ifndef RIG_TELEMETRY_CAPACITY
#define RIG_TELEMETRY_CAPACITY 256u
#endif

#define RIG_TELEMETRY_WIRE 0xFFu

typedef struct rig_telemetry_record {
    uint32_t tick;
    uint8_t state;         /* rig_state */
    uint8_t fault;         /* rig_fault_reason of the active fault, 0 if none */
    uint16_t saturated_mask; /* bit j: joint j's command was clamped this tick */
    uint32_t sample_index; /* the plan sample the reference is at or just past: floor(tau) */
    float rate;            /* playback rate: plan samples per tick, 0..1 */
    float phase;           /* tau - sample_index, in [0, 1): r lies between that sample and the next */
    uint8_t mode;          /* rig_output_mode: which command was sent; RIG_TELEMETRY_WIRE for a
                              record read from the serial link, whose command is in both */
    /* Positions in the tick's fixed point (rig_position.h); rig_pos_to_rad for radians. */
    rig_pos reference[RIG_MAX_JOINTS];        /* r[k] */
    rig_pos compensated[RIG_MAX_JOINTS];      /* u[k] */
    rig_pos feedback[RIG_MAX_JOINTS];         /* measured theta */
    rig_pos command_position[RIG_MAX_JOINTS]; /* sent, RIG_OUTPUT_POSITION */
    float command_volts[RIG_MAX_JOINTS];      /* sent, V, RIG_OUTPUT_VELOCITY */
    uint16_t outputs;      /* bit o: the plan's event output o is on after this tick */
    uint16_t events_fired; /* the plan's events fired this tick (rig_events.h) */
} rig_telemetry_record;

typedef struct rig_telemetry {
    rig_telemetry_record ring[RIG_TELEMETRY_CAPACITY];
    volatile uint32_t head; /* next to write; only the tick moves it */
    volatile uint32_t tail; /* next to read; only the port moves it */
    uint32_t dropped;
} rig_telemetry;

void rig_telemetry_init(rig_telemetry *telemetry);
/* The tick writes its record in place, not through a copy (a record is some 300 B, which a
 * copy and the clearing of a local would cost again every tick): claim returns the free slot,
 * or NULL if the ring is full (the record is dropped and counted); publish hands the claimed
 * slot to the port. A slot keeps what it last held in the fields a record does not set: the
 * joints past joint_count are zero from init on, since a runtime's joint count never changes. */
rig_telemetry_record *rig_telemetry_claim(rig_telemetry *telemetry);
void rig_telemetry_publish(rig_telemetry *telemetry);
/* Returns 1 and copies the oldest record, or 0 if the ring is empty. */
int rig_telemetry_pop(rig_telemetry *telemetry, rig_telemetry_record *record);

/* For reports, outside the tick (they compute in double): tau, in samples; and joint j's
 * command as sent, rad (position mode) or V (velocity mode). */
double rig_telemetry_plan_position(const rig_telemetry_record *record);
double rig_telemetry_command(const rig_telemetry_record *record, int joint);

#endif
