#include "rig_events.h"

#include <string.h>

void rig_events_init(rig_events *events)
{
    memset(events, 0, sizeof *events);
}

int rig_events_push(rig_events *events, const rig_td_event *event)
{
    if (events->count >= RIG_EVENT_CAPACITY || events->next > 0 || events->ended ||
        event->output >= RIG_TD_MAX_OUTPUTS ||
        (events->count > 0 && event->sample < events->event[events->count - 1].sample)) {
        return -1;
    }
    events->event[events->count++] = *event;
    return 0;
}

static void set_output(rig_events *events, const rig_hal *hal, uint16_t output, bool on,
                       double value)
{
    uint16_t bit = (uint16_t)(1u << output);
    events->outputs = on ? (uint16_t)(events->outputs | bit) : (uint16_t)(events->outputs & ~bit);
    /* NULL-safe: a back-end without outputs only has them recorded (telemetry). An output
     * the back-end fails to switch is not retried: the telemetry still shows what was asked. */
    if (hal->outputs != NULL && hal->outputs->set_output != NULL) {
        (void)hal->outputs->set_output(hal->context, output, on, value);
    }
}

uint32_t rig_events_advance(rig_events *events, uint32_t sample, const rig_hal *hal)
{
    uint32_t fired = 0;
    while (!events->ended && events->next < events->count &&
           sample >= events->event[events->next].sample) {
        const rig_td_event *e = &events->event[events->next++];
        set_output(events, hal, e->output, e->on != 0, e->value);
        fired++;
    }
    return fired;
}

uint32_t rig_events_end(rig_events *events, const rig_hal *hal)
{
    if (events->ended) {
        return 0;
    }
    events->ended = true;
    events->dropped = events->count - events->next;
    uint32_t switched = 0;
    for (uint16_t o = 0; o < RIG_TD_MAX_OUTPUTS; o++) {
        if (events->outputs & (1u << o)) {
            set_output(events, hal, o, false, 0.0);
            switched++;
        }
    }
    return switched;
}
