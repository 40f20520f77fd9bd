#ifndef RIG_EVENTS_H
#define RIG_EVENTS_H

/* The event cursor: a plan's events (taught data version 3: an output switched at a sample,
 * a G-code program's M3/M5 ..., docs/gcode.md) fired as playback passes their samples.
 *
 * The port pushes the plan's events before it arms (they come before the samples in the
 * file). Each tick the runtime advances the cursor to the playback position tau (in samples,
 * time-scaled: feed override, hold and a controlled stop slow it, so the events keep to the
 * path, not to the clock): every event whose sample tau has reached fires, in order, through
 * the HAL's optional output op. When the plan ends (DONE, STOPPED, FAULT) the events not yet
 * fired are dropped and every output still on is switched off, as RS274/NGC's M2 turns the
 * spindle and coolant off: a glue gun never keeps dispensing on an arm that has stopped short
 * of its path. Fixed capacity, no heap, O(events fired) per tick. */

#include <stdbool.h>
#include <stdint.h>

#include "rig_hal.h"
#include "rig_taught_data.h"

/* Events one plan may carry on the device: a build option. */
#ifndef RIG_EVENT_CAPACITY
#define RIG_EVENT_CAPACITY 64u
#endif

typedef struct rig_events {
    rig_td_event event[RIG_EVENT_CAPACITY];
    uint32_t count; /* pushed */
    uint32_t next;  /* the first not yet fired */
    uint16_t outputs; /* bit o: output o is on */
    uint32_t dropped; /* not fired because the plan ended first */
    bool ended;
} rig_events;

void rig_events_init(rig_events *events);
/* Appends one event; -1 (and nothing changes) when full, after the plan has started to fire,
 * or for an event before the last one's sample or an output of RIG_TD_MAX_OUTPUTS or more. */
int rig_events_push(rig_events *events, const rig_td_event *event);
/* Fires, through hal->outputs->set_output when the back-end has one, every event whose
 * sample the playback has reached: `sample` is floor(tau), the sample the playback is at or
 * just past (tau >= k is floor(tau) >= k for a whole k); returns how many fired. */
uint32_t rig_events_advance(rig_events *events, uint32_t sample, const rig_hal *hal);
/* The plan has ended: drops the events not fired and switches every output that is on off;
 * returns how many outputs it switched. Once only: later calls do nothing. */
uint32_t rig_events_end(rig_events *events, const rig_hal *hal);

#endif
