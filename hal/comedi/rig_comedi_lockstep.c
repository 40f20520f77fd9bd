#define _POSIX_C_SOURCE 200809L
#include "rig_comedi_lockstep.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <time.h>

static void semaphore_name(char *out, size_t size, const char *name, const char *side)
{
    snprintf(out, size, "/%s-%s", name, side);
}

int rig_comedi_lockstep_open(rig_comedi_lockstep *lockstep, const char *name,
                             uint32_t timeout_ms)
{
    char path[RIG_COMEDI_LOCKSTEP_NAME_SIZE + 16];
    lockstep->timeout_ms = timeout_ms;
    semaphore_name(path, sizeof path, name, "command");
    lockstep->command = sem_open(path, O_CREAT, 0600, 0);
    if (lockstep->command == SEM_FAILED) return -1;
    semaphore_name(path, sizeof path, name, "feedback");
    lockstep->feedback = sem_open(path, O_CREAT, 0600, 0);
    if (lockstep->feedback == SEM_FAILED) {
        int error = errno;
        sem_close(lockstep->command);
        errno = error;
        return -1;
    }
    return 0;
}

void rig_comedi_lockstep_close(rig_comedi_lockstep *lockstep)
{
    sem_close(lockstep->command);
    sem_close(lockstep->feedback);
}

void rig_comedi_lockstep_unlink(const char *name)
{
    char path[RIG_COMEDI_LOCKSTEP_NAME_SIZE + 16];
    semaphore_name(path, sizeof path, name, "command");
    sem_unlink(path);
    semaphore_name(path, sizeof path, name, "feedback");
    sem_unlink(path);
}

/* A signal ends the wait only where until_signal says so: the HAL's side keeps waiting (a
 * signal there asks rig-play for a controlled stop, which needs the plant's answer), the
 * plant's side stops. */
static int timed_wait(sem_t *semaphore, uint32_t timeout_ms, bool until_signal)
{
    struct timespec until;
    clock_gettime(CLOCK_REALTIME, &until); /* sem_timedwait's clock */
    until.tv_sec += (time_t)(timeout_ms / 1000u);
    until.tv_nsec += (long)(timeout_ms % 1000u) * 1000000L;
    if (until.tv_nsec >= 1000000000L) {
        until.tv_sec++;
        until.tv_nsec -= 1000000000L;
    }
    while (sem_timedwait(semaphore, &until) != 0) {
        if (errno != EINTR || until_signal) return -1;
    }
    return 0;
}

void rig_comedi_lockstep_command_written(void *lockstep)
{
    sem_post(((rig_comedi_lockstep *)lockstep)->command);
}

int rig_comedi_lockstep_await_feedback(void *lockstep)
{
    rig_comedi_lockstep *l = lockstep;
    return timed_wait(l->feedback, l->timeout_ms, false);
}

int rig_comedi_lockstep_await_command(rig_comedi_lockstep *lockstep)
{
    return timed_wait(lockstep->command, lockstep->timeout_ms, true);
}

void rig_comedi_lockstep_feedback_written(rig_comedi_lockstep *lockstep)
{
    sem_post(lockstep->feedback);
}
