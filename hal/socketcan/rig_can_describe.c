#include "rig_can_describe.h"

#include <inttypes.h>
#include <stdio.h>

void rig_can_describe_fault(const rig_can_master *m, char *text, size_t size)
{
    int a = m->fault_axis;
    if (a < 0 || a >= (int)m->config.axis_count) {
        if (m->fault == RIG_CAN_FAULT_COB_COLLISION) {
            snprintf(text, size, "the bus: %s: a TPDO on 0x%03" PRIX32 " from node %" PRIu32
                     ", which the master did not map", rig_can_fault_name(m->fault),
                     m->fault_detail, m->fault_detail & 0x7Fu);
            return;
        }
        snprintf(text, size, "the bus: %s", rig_can_fault_name(m->fault));
        return;
    }
    const rig_can_axis *ax = &m->axis[a];
    const rig_can_sdo_step *st = rig_can_master_failed_step(m, a);
    int n = snprintf(text, size, "node %u (joint %d): %s", m->config.axis[a].node_id, a + 1,
                     rig_can_fault_name(m->fault));
    if (n < 0 || (size_t)n >= size) {
        return;
    }
    char *rest = text + n;
    size_t room = size - (size_t)n;
    if (m->fault == RIG_CAN_FAULT_COB_COLLISION) {
        snprintf(rest, room, ": two TPDOs on 0x%03" PRIX32 " answered one SYNC: another node "
                 "sends on node %u's COB-ID", m->fault_detail, m->config.axis[a].node_id);
    } else if (m->fault == RIG_CAN_FAULT_LATE) {
        snprintf(rest, room, ": %" PRIu32 " in a row answered an earlier SYNC (counter 1..%u "
                 "echoed by 0x%08" PRIX32 ")", m->fault_detail, m->config.sync_counter,
                 m->config.cycle_echo);
    } else if (st == NULL) {
        snprintf(rest, room, ", detail 0x%" PRIx32, m->fault_detail);
    } else if (m->fault == RIG_CAN_FAULT_CONFIG_MISMATCH) {
        snprintf(rest, room, ": 0x%04X:%02X expected 0x%08" PRIX32 ", found 0x%08" PRIX32,
                 st->index, st->subindex, st->value, ax->found);
    } else if (m->fault == RIG_CAN_FAULT_SDO_ABORT) {
        if (st->check) {
            snprintf(rest, room, " 0x%08" PRIX32 " on reading 0x%04X:%02X", m->fault_detail,
                     st->index, st->subindex);
        } else {
            snprintf(rest, room, " 0x%08" PRIX32 " on writing 0x%08" PRIX32 " to 0x%04X:%02X",
                     m->fault_detail, st->value, st->index, st->subindex);
        }
    } else {
        snprintf(rest, room, ": no answer to %s 0x%04X:%02X in %" PRIu32 " ms",
                 st->check || st->text ? "reading" : "writing", st->index, st->subindex,
                 m->config.sdo_timeout_ms);
    }
}
