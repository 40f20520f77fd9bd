#ifndef RIG_CAN_DESCRIBE_H
#define RIG_CAN_DESCRIBE_H

/* The master's fault as a sentence for the operator: the node and joint, the reason, and for
 * a start-up SDO request that failed its object with the expected and found values, e.g.
 *   "node 3 (joint 3): configuration mismatch: 0x1A00:02 expected 0x60640020, found
 *    0x606C0020"
 * Linux tools only (snprintf); the protocol logic itself never formats text. */

#include <stddef.h>

#include "rig_can_master.h"

/* Writes the sentence for the master's first fault into text (always terminated). */
void rig_can_describe_fault(const rig_can_master *master, char *text, size_t size);

#endif
