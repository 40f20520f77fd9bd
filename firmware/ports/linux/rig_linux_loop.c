#define _POSIX_C_SOURCE 200809L
#include "rig_linux_loop.h"

#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#define NS_PER_S 1000000000LL

int rig_linux_make_realtime(int priority, char *warning, size_t warning_size)
{
    int problems = 0;
    warning[0] = '\0';
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
        snprintf(warning, warning_size, "mlockall: %s", strerror(errno));
        problems++;
    }
    struct sched_param param = {.sched_priority = priority};
    if (sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
        size_t used = strlen(warning);
        snprintf(warning + used, warning_size - used, "%sSCHED_FIFO %d: %s",
                 problems ? "; " : "", priority, strerror(errno));
        problems++;
    }
    return problems ? -1 : 0;
}

static int64_t to_ns(const struct timespec *t)
{
    return (int64_t)t->tv_sec * NS_PER_S + t->tv_nsec;
}

static struct timespec from_ns(int64_t ns)
{
    struct timespec t = {.tv_sec = (time_t)(ns / NS_PER_S), .tv_nsec = (long)(ns % NS_PER_S)};
    return t;
}

static int sleep_until(int64_t wake_ns)
{
    struct timespec wake = from_ns(wake_ns);
    int status;
    do {
        status = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, NULL);
    } while (status == EINTR);
    return status == 0 ? 0 : -1;
}

int rig_linux_run(const rig_linux_loop *loop, rig_linux_loop_stats *stats)
{
    memset(stats, 0, sizeof *stats);
    int64_t period = (int64_t)loop->rt->config.period_ns;
    struct timespec now;
    if (clock_gettime(CLOCK_MONOTONIC, &now) != 0) {
        return -1;
    }
    int64_t next = to_ns(&now) + period;
    for (;;) {
        if (!loop->before_tick(loop->rt, loop->context)) {
            return 0;
        }
        if (!loop->as_fast_as_possible) {
            if (sleep_until(next) != 0 || clock_gettime(CLOCK_MONOTONIC, &now) != 0) {
                return -1;
            }
            int64_t late = to_ns(&now) - next;
            if (late > stats->worst_lateness_ns) stats->worst_lateness_ns = late;
            if (late >= period) {
                /* Skip the missed wake-ups rather than tick in a burst to catch up: a burst
                 * would send the drives several periods of motion at once. */
                stats->overruns++;
                next += (late / period) * period;
            }
            next += period;
        }
        rig_runtime_tick(loop->rt);
        stats->ticks++;
        if (!loop->after_tick(loop->rt, loop->context)) {
            return 0;
        }
    }
}
