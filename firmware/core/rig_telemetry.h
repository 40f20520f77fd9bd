#ifndef RIG_TELEMETRY_H
#define RIG_TELEMETRY_H

/* Per-tick records in a fixed-size ring. The tick writes, the port drains (between ticks, or
 * from a lower-priority context on a single-producer single-consumer basis). When the port
 * falls behind, new records are dropped and counted: the tick never waits. */

#include <stdint.h>

#include "rig_joints.h"

/* Records the ring holds: a power of two, a build option (the Cortex-M image keeps few: its
 * main loop drains the ring between ticks). */
#ifndef RIG_TELEMETRY_CAPACITY
#define RIG_TELEMETRY_CAPACITY 256u
#endif

typedef struct rig_telemetry_record {
    uint32_t tick;
    uint8_t state;         /* rig_state */
    uint8_t fault;         /* rig_fault_reason of the active fault, 0 if none */
    uint16_t saturated_mask; /* bit j: joint j's command was clamped this tick */
    uint32_t sample_index; /* the plan sample the reference is at or just past */
    float rate;            /* playback rate: plan samples per tick, 0..1 */
    double plan_position;  /* tau, in samples: r lies between samples floor(tau) and the next */
    double reference[RIG_MAX_JOINTS];   /* r[k], rad */
    double compensated[RIG_MAX_JOINTS]; /* u[k], rad */
    double feedback[RIG_MAX_JOINTS];    /* measured theta, rad */
    double command[RIG_MAX_JOINTS];     /* position (rad) or voltage (V) sent */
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
/* Returns 0, or -1 if the ring was full (the record is dropped and counted). */
int rig_telemetry_push(rig_telemetry *telemetry, const rig_telemetry_record *record);
/* Returns 1 and copies the oldest record, or 0 if the ring is empty. */
int rig_telemetry_pop(rig_telemetry *telemetry, rig_telemetry_record *record);

#endif
