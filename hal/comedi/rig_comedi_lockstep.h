#ifndef RIG_COMEDI_LOCKSTEP_H
#define RIG_COMEDI_LOCKSTEP_H

/* Lockstep between the Comedi HAL and a loopback plant (tests/comedi), a test mode for an
 * emulated bench where time means nothing (qemu TCG): two POSIX named semaphores,
 * /NAME-command (posted by the HAL after every write) and /NAME-feedback (posted by the plant
 * once it has read that command, advanced one period and written the new position). The data
 * itself goes through the Comedi devices; only the turn-taking goes through here. */

#include <stdbool.h>
#include <stdint.h>

#include <semaphore.h>

#define RIG_COMEDI_LOCKSTEP_NAME_SIZE 48

typedef struct rig_comedi_lockstep {
    sem_t *command;
    sem_t *feedback;
    uint32_t timeout_ms;
} rig_comedi_lockstep;

/* Opens (creating if need be) both semaphores. Returns 0, or -1 with errno set. */
int rig_comedi_lockstep_open(rig_comedi_lockstep *lockstep, const char *name,
                             uint32_t timeout_ms);
void rig_comedi_lockstep_close(rig_comedi_lockstep *lockstep);
/* Removes both names (the plant's side, before it starts). */
void rig_comedi_lockstep_unlink(const char *name);

/* The HAL's side (rig_comedi_hooks). */
void rig_comedi_lockstep_command_written(void *lockstep);
int rig_comedi_lockstep_await_feedback(void *lockstep);

/* The plant's side: waits for a command (0, or -1 after timeout_ms or a signal), posts the
 * feedback. */
int rig_comedi_lockstep_await_command(rig_comedi_lockstep *lockstep);
void rig_comedi_lockstep_feedback_written(rig_comedi_lockstep *lockstep);

#endif
