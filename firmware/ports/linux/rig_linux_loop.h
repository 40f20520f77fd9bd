#ifndef RIG_LINUX_LOOP_H
#define RIG_LINUX_LOOP_H

/* The Linux port: calls rig_runtime_tick once per period from a clock_nanosleep loop on
 * CLOCK_MONOTONIC with absolute wake-up times (no drift), under SCHED_FIFO with locked
 * memory where the process may have them; or back to back, for simulation. */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rig_runtime.h"

typedef struct rig_linux_loop_stats {
    uint64_t ticks;
    uint64_t overruns;      /* ticks that started a whole period or more late */
    int64_t worst_lateness_ns;
} rig_linux_loop_stats;

/* Called before and after every tick: the port's work that is not the runtime's (feeding
 * samples, draining telemetry, deciding to stop). Returning false ends the loop. */
typedef bool (*rig_linux_hook)(rig_runtime *rt, void *context);

typedef struct rig_linux_loop {
    rig_runtime *rt;
    bool as_fast_as_possible;
    rig_linux_hook before_tick;
    rig_linux_hook after_tick;
    void *context;
} rig_linux_loop;

/* Tries mlockall and SCHED_FIFO at the given priority. Returns 0 if both took; otherwise
 * writes what did not into warning (never fatal: a desktop or a container refuses them). */
int rig_linux_make_realtime(int priority, char *warning, size_t warning_size);

/* Runs until a hook returns false. Returns 0, or -1 if the clock failed. */
int rig_linux_run(const rig_linux_loop *loop, rig_linux_loop_stats *stats);

#endif
