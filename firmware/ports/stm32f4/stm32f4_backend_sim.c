/* The image's back-end for the emulator test (stm32f4_backend.h): the simulated PI servo of
 * eq. (4) inside the generator, in double on purpose (the physics stand-in, not the
 * generator's tick: tools/firmware_budget.py's SIMULATED_SERVO). */
#include "stm32f4_backend.h"

#include "rig_sim_hal.h"

const char rig_backend_name[] = "simulated servo";
const rig_record_hal rig_backend_record_hal = RIG_RECORD_HAL_SIM;

static rig_sim sim;

int rig_backend_init(const rig_device_record *record, rig_hal *hal, const char **why)
{
    int bad_joint = -1;
    if (rig_sim_init(&sim, &record->sim, &bad_joint) != 0) {
        /* The field, not the joint: a literal, no buffer in RAM (the budget has 4 B to spare).
         * rig-image makes the same check on the record it writes, naming the joint. */
        *why = "field 'sim': the simulated servo cannot use it";
        return -1;
    }
    *hal = rig_sim_hal(&sim);
    return 0;
}

int rig_backend_start(const char **why)
{
    (void)why;
    return 0;
}

void rig_backend_count_tick(bool runtime_ticking)
{
    (void)runtime_ticking;
}

/* The simulated servo has no outputs to make safe. */
void rig_backend_safe(void)
{
}
