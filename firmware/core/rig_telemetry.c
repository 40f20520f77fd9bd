#include "rig_telemetry.h"

#include <stdatomic.h>
#include <string.h>

void rig_telemetry_init(rig_telemetry *t)
{
    memset(t, 0, sizeof *t);
}

/* head and tail run freely and wrap at 2^32; their difference is the fill level because the
 * capacity is a power of two. */
rig_telemetry_record *rig_telemetry_claim(rig_telemetry *t)
{
    uint32_t head = t->head;
    if (head - t->tail >= RIG_TELEMETRY_CAPACITY) {
        t->dropped++;
        return NULL;
    }
    return &t->ring[head % RIG_TELEMETRY_CAPACITY];
}

void rig_telemetry_publish(rig_telemetry *t)
{
    /* The record must be complete before the port can see the new head (the tick may be an
     * interrupt on a single core: a compiler fence is the barrier that matters there). */
    atomic_signal_fence(memory_order_release);
    t->head = t->head + 1u;
}

int rig_telemetry_pop(rig_telemetry *t, rig_telemetry_record *record)
{
    uint32_t tail = t->tail;
    if (tail == t->head) {
        return 0;
    }
    atomic_signal_fence(memory_order_acquire);
    *record = t->ring[tail % RIG_TELEMETRY_CAPACITY];
    atomic_signal_fence(memory_order_release); /* the copy is done before the slot is freed */
    t->tail = tail + 1u;
    return 1;
}

double rig_telemetry_plan_position(const rig_telemetry_record *record)
{
    return (double)record->sample_index + (double)record->phase;
}

double rig_telemetry_command(const rig_telemetry_record *record, int joint)
{
    /* RIG_OUTPUT_VELOCITY is 1 (rig_hal.h, which this file does not include) */
    return record->mode == 1 ? (double)record->command_volts[joint]
                             : rig_pos_to_rad(record->command_position[joint]);
}
