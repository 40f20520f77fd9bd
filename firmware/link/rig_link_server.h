#ifndef RIG_LINK_SERVER_H
#define RIG_LINK_SERVER_H

/* The device side of the serial link (docs/serial-link.md): reads command frames from a byte
 * stream, acts on them through the runtime's public API (rig_runtime.h), answers each, streams
 * telemetry records, takes plan uploads into the plan partition and feeds a valid plan into
 * the runtime's sample FIFO. It never reads a clock and never waits.
 *
 * What a port does (the STM32 image, a Linux harness):
 *
 *   static rig_link_server link;             // about 6 KB; static, never on the stack
 *   rig_link_server_init(&link, &rt, &io, &store);   // after rig_runtime_init
 *   rig_link_server_check_stored(&link, size);       // optional: a plan flashed with the image
 *   for (;;) {                                // the main loop, NOT the tick interrupt
 *       rig_link_server_poll(&link);
 *       ...                                   // the port's other work; WFI if idle
 *   }
 *
 * and provides:
 *   - io.read(context, data, size): the bytes received since the last call, at most size,
 *     without waiting (0 if none): a USART RX ring drained, a pty or socket read O_NONBLOCK.
 *   - io.write(context, data, size): queues up to size bytes without waiting and returns how
 *     many it took (a USART TX ring; a short count is fine, the server sends the rest later).
 *   - io.lock / io.unlock (may be NULL where the tick never interrupts the main loop, as on
 *     Linux): keep the tick from running in between (mask SysTick). The server holds the lock
 *     only around rig_runtime_arm/start/disarm/reset and the state reads they depend on, a
 *     few microseconds, never around I/O or the plan partition.
 *   - store: the plan partition (rig_link_plan.h): erase, write, read, capacity.
 *
 * What poll may do, and what it may not: it is bounded per call (at most one command frame,
 * RIG_LINK_SERVER_READ bytes read, one partition chunk for the check and one for the feeder,
 * RIG_LINK_SERVER_FEED samples pushed, RIG_LINK_SERVER_TELEMETRY telemetry frames sent); it
 * calls the runtime's main-loop functions only (rig_runtime.h, "Contexts"); it drains the
 * telemetry ring, so no one else may pop it (while no host listens the records are dropped).
 * An upload's begin erases the partition, which on a single-bank flash also stalls the tick:
 * uploads are refused unless the runtime is IDLE, DONE, STOPPED or FAULT (no motion under way).
 * Poll must be called often enough to keep the FIFO ahead of the tick: at least once per
 * RIG_LINK_SERVER_FEED ticks, and as often as telemetry is wanted.
 *
 * Sequence numbers: every command but STATUS must carry the sequence the server expects next
 * (STATUS reports it), and each such command uses one up whether it is accepted or refused;
 * a replayed or out-of-order command is refused (RIG_LINK_BAD_SEQUENCE) and does nothing.
 * Telemetry frames carry their own count. */

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "rig_link_frame.h"
#include "rig_link_messages.h"
#include "rig_link_plan.h"
#include "rig_runtime.h"

#define RIG_LINK_SERVER_READ 64u      /* bytes read from io per poll, at most */
#define RIG_LINK_SERVER_FEED 64u      /* samples pushed into the FIFO per poll, at most */
#define RIG_LINK_SERVER_TELEMETRY 4u  /* telemetry frames sent per poll, at most */

typedef struct rig_link_io {
    size_t (*read)(void *context, uint8_t *data, size_t size);
    size_t (*write)(void *context, const uint8_t *data, size_t size);
    void (*lock)(void *context);
    void (*unlock)(void *context);
    void *context;
} rig_link_io;

typedef struct rig_link_server {
    rig_runtime *rt;
    rig_link_io io;
    rig_link_plan plan;
    rig_link_decoder decoder;
    uint8_t rx[RIG_LINK_SERVER_READ];
    size_t rx_filled, rx_at;
    uint8_t tx[RIG_LINK_MAX_ENCODED]; /* one encoded frame being sent */
    size_t tx_filled, tx_sent;
    rig_link_frame frame; /* the command being decoded and served */
    rig_link_frame reply; /* the frame being built */
    uint32_t next_sequence;
    uint32_t commit_sequence; /* of the commit whose check is under way */
    bool commit_reply_due;    /* a commit (not a stored plan's check) waits for its answer */
    uint32_t telemetry_sequence;
    uint32_t last_tick; /* of the newest telemetry record taken */
    bool telemetry_on;
} rig_link_server;

/* The runtime must have been initialised. Starts with telemetry off, no plan, and the next
 * sequence number 1. */
void rig_link_server_init(rig_link_server *server, rig_runtime *rt, const rig_link_io *io,
                          const rig_link_store *store);

/* A plan already in the partition at boot (flashed with the image), size bytes: the following
 * polls check it as a commit would, silently; once valid, ARM may use it, as STATUS shows. */
void rig_link_server_check_stored(rig_link_server *server, uint32_t size);

/* One bounded round of work (see above). Call from the main loop. */
void rig_link_server_poll(rig_link_server *server);

/* Arm and start without a host, with telemetry streaming: what ARM, START and TELEMETRY 1
 * would do, for a generator flashed to start at power-on (the emulator test, bench demos).
 * The runtime must be IDLE with feedback and the stored plan VALID (RIG_ERR_STATE otherwise);
 * else the runtime's own result. */
rig_result rig_link_server_autostart(rig_link_server *server);

/* Queues as much of the stored, VALID plan as the FIFO takes, as ARM does first, so that a
 * later ARM or autostart has little left to do (a port calls it before its tick starts).
 * RIG_ERR_STATE unless the runtime is IDLE and the plan VALID. */
rig_result rig_link_server_queue(rig_link_server *server);

/* Nothing left to send: no frame under way and no telemetry record waiting. */
bool rig_link_server_idle(const rig_link_server *server);

#endif
