#include "rig_link_server.h"

#include <string.h>

#include "rig_td_layout.h"

void rig_link_server_init(rig_link_server *server, rig_runtime *rt, const rig_link_io *io,
                          const rig_link_store *store)
{
    memset(server, 0, sizeof *server);
    server->rt = rt;
    server->io = *io;
    rig_link_plan_init(&server->plan, store);
    rig_link_decoder_init(&server->decoder);
    server->next_sequence = 1;
}

static void lock(rig_link_server *server)
{
    if (server->io.lock) server->io.lock(server->io.context);
}

static void unlock(rig_link_server *server)
{
    if (server->io.unlock) server->io.unlock(server->io.context);
}

static void flush(rig_link_server *server)
{
    while (server->tx_sent < server->tx_filled) {
        size_t n = server->io.write(server->io.context, server->tx + server->tx_sent,
                                    server->tx_filled - server->tx_sent);
        if (n == 0) return;
        server->tx_sent += n;
    }
    server->tx_filled = 0;
    server->tx_sent = 0;
}

static bool tx_idle(const rig_link_server *server)
{
    return server->tx_filled == 0;
}

/* Encodes server->reply (type, length and payload set) with this sequence and sends it. */
static void send_frame(rig_link_server *server, uint32_t sequence)
{
    server->reply.version = RIG_LINK_VERSION;
    server->reply.sequence = sequence;
    server->tx_filled = rig_link_encode(&server->reply, server->tx, sizeof server->tx);
    server->tx_sent = 0;
    flush(server);
}

static void send_status(rig_link_server *server, uint32_t sequence)
{
    const rig_runtime *rt = server->rt;
    const rig_fault *fault = rig_runtime_fault(rt);
    const rig_link_plan *plan = &server->plan;
    bool valid = plan->state == RIG_LINK_PLAN_STATE_VALID;
    rig_link_status status;
    memset(&status, 0, sizeof status);
    status.state = (uint8_t)rig_runtime_state(rt);
    status.fault = (uint8_t)fault->reason;
    status.fault_joint = fault->joint < 0 ? 0xFF : (uint8_t)fault->joint;
    status.plan_state = (uint8_t)plan->state;
    status.fault_detail = fault->detail;
    status.fault_value = (double)fault->value;
    status.fault_limit = (double)fault->limit;
    status.samples_played = rig_runtime_samples_played(rt);
    status.plan_samples = valid ? plan->header.sample_count : 0;
    status.plan_size = valid ? plan->size : 0;
    status.plan_crc = valid ? plan->crc : 0;
    status.next_sequence = server->next_sequence;
    status.tick = server->last_tick;
    rig_link_put_status(&server->reply, &status);
    send_frame(server, sequence);
}

static void send_refusal(rig_link_server *server, const rig_link_refusal *refusal,
                         uint32_t sequence)
{
    rig_link_put_refusal(&server->reply, refusal);
    send_frame(server, sequence);
}

static void refuse(rig_link_server *server, uint8_t command, rig_link_reason reason,
                   uint32_t detail, uint32_t sequence)
{
    rig_link_refusal refusal = {command, (uint8_t)reason, 0, 0xFF, detail, 0};
    send_refusal(server, &refusal, sequence);
}

static bool known_command(uint8_t type)
{
    return (type >= RIG_LINK_CMD_STATUS && type <= RIG_LINK_CMD_DISARM) ||
           (type >= RIG_LINK_CMD_UPLOAD_BEGIN && type <= RIG_LINK_CMD_UPLOAD_COMMIT);
}

/* The payload size each command must have (chunks: at least an offset and one byte). */
static bool payload_fits(const rig_link_frame *frame)
{
    switch (frame->type) {
    case RIG_LINK_CMD_FEED_OVERRIDE: return frame->length == 2;
    case RIG_LINK_CMD_TELEMETRY: return frame->length == 1 && frame->payload[0] <= 1;
    case RIG_LINK_CMD_UPLOAD_BEGIN:
    case RIG_LINK_CMD_UPLOAD_COMMIT: return frame->length == 4;
    case RIG_LINK_CMD_UPLOAD_CHUNK:
        return frame->length > 4 && frame->length <= 4 + RIG_LINK_CHUNK_MAX;
    default: return frame->length == 0;
    }
}

static rig_link_reason from_result(rig_result result)
{
    return result == RIG_OK ? RIG_LINK_OK : RIG_LINK_WRONG_STATE;
}

/* Queues as much of the plan as the FIFO takes, from its first sample or where an earlier
 * attempt left the feed. The runtime is IDLE and the plan VALID. */
static void queue(rig_link_server *server)
{
    rig_runtime *rt = server->rt;
    rig_link_plan *plan = &server->plan;
    /* An empty FIFO is a fresh start; otherwise an earlier attempt left this plan's feed
     * under way, and it goes on from where it is. */
    if (rig_runtime_fifo_space(rt) == RIG_SAMPLE_FIFO_CAPACITY) rig_link_plan_feed_begin(plan);
    /* Bounded by the FIFO: each round reads one chunk, and stops once nothing more fits. */
    for (uint32_t round = 0; round < RIG_SAMPLE_FIFO_CAPACITY && plan->feeding &&
                             rig_runtime_fifo_space(rt) > 0;
         round++) {
        rig_link_plan_feed(plan, rt, RIG_SAMPLE_FIFO_CAPACITY);
    }
}

/* Queues the plan's first samples from the partition (the reserve the runtime wants queued at
 * arm), then arms on the header the check passed. The runtime is IDLE and the plan VALID. */
static rig_result queue_and_arm(rig_link_server *server)
{
    queue(server);
    lock(server);
    rig_result result = rig_runtime_arm(server->rt, &server->plan.header);
    unlock(server);
    return result;
}

/* ARM: queue_and_arm, answered. */
static void arm(rig_link_server *server, uint32_t sequence)
{
    rig_runtime *rt = server->rt;
    rig_link_plan *plan = &server->plan;
    rig_state state = rig_runtime_state(rt);
    if (state != RIG_STATE_IDLE) {
        refuse(server, RIG_LINK_CMD_ARM, RIG_LINK_WRONG_STATE, (uint32_t)state, sequence);
        return;
    }
    if (plan->state != RIG_LINK_PLAN_STATE_VALID) {
        refuse(server, RIG_LINK_CMD_ARM, RIG_LINK_NO_PLAN, plan->state, sequence);
        return;
    }
    rig_result result = queue_and_arm(server);
    if (result == RIG_OK) {
        send_status(server, sequence);
    } else if (result == RIG_ERR_MISMATCH) {
        const rig_fault *fault = rig_runtime_fault(rt);
        rig_link_refusal refusal = {RIG_LINK_CMD_ARM, RIG_LINK_PLAN_MISMATCH,
                                    (uint8_t)fault->reason,
                                    fault->joint < 0 ? 0xFF : (uint8_t)fault->joint,
                                    fault->detail, 0};
        send_refusal(server, &refusal, sequence);
    } else if (result == RIG_ERR_ARGUMENT) {
        /* The reserve could not be queued: the partition stopped reading as the plan. */
        refuse(server, RIG_LINK_CMD_ARM, RIG_LINK_STORE_FAILED, 0, sequence);
    } else {
        refuse(server, RIG_LINK_CMD_ARM, RIG_LINK_WRONG_STATE, (uint32_t)state, sequence);
    }
}

/* An upload erases the partition: only while nothing moves and no plan is queued. */
static bool may_upload(const rig_runtime *rt)
{
    rig_state state = rig_runtime_state(rt);
    if (state == RIG_STATE_IDLE) return rig_runtime_fifo_space(rt) == RIG_SAMPLE_FIFO_CAPACITY;
    return state == RIG_STATE_DONE || state == RIG_STATE_STOPPED || state == RIG_STATE_FAULT;
}

static void upload(rig_link_server *server, const rig_link_frame *frame)
{
    rig_link_plan *plan = &server->plan;
    uint32_t value = rig_td_get_u32(frame->payload);
    rig_link_reason reason;
    if (!may_upload(server->rt)) {
        reason = RIG_LINK_WRONG_STATE;
    } else if (frame->type == RIG_LINK_CMD_UPLOAD_BEGIN) {
        reason = rig_link_plan_begin(plan, value);
    } else if (frame->type == RIG_LINK_CMD_UPLOAD_CHUNK) {
        reason = rig_link_plan_chunk(plan, value, frame->payload + 4, frame->length - 4u);
    } else {
        reason = rig_link_plan_commit(plan, value, rig_runtime_config(server->rt));
        if (reason == RIG_LINK_OK) {
            server->commit_sequence = frame->sequence; /* answered when the check ends */
            server->commit_reply_due = true;
            return;
        }
    }
    if (reason == RIG_LINK_OK) {
        send_status(server, frame->sequence);
    } else {
        refuse(server, frame->type, reason,
               reason == RIG_LINK_UPLOAD_OFFSET ? plan->received : 0, frame->sequence);
    }
}

static void command(rig_link_server *server, const rig_link_frame *frame)
{
    rig_runtime *rt = server->rt;
    uint32_t sequence = frame->sequence;
    if (frame->type == RIG_LINK_CMD_STATUS) {
        send_status(server, sequence);
        return;
    }
    if (!known_command(frame->type)) {
        refuse(server, frame->type, RIG_LINK_UNKNOWN_COMMAND, frame->type, sequence);
        return;
    }
    if (sequence != server->next_sequence) {
        refuse(server, frame->type, RIG_LINK_BAD_SEQUENCE, server->next_sequence, sequence);
        return;
    }
    server->next_sequence++;
    if (!payload_fits(frame)) {
        refuse(server, frame->type, RIG_LINK_BAD_PAYLOAD, frame->length, sequence);
        return;
    }
    rig_link_reason reason = RIG_LINK_OK;
    switch (frame->type) {
    case RIG_LINK_CMD_ARM: arm(server, sequence); return;
    case RIG_LINK_CMD_UPLOAD_BEGIN:
    case RIG_LINK_CMD_UPLOAD_CHUNK:
    case RIG_LINK_CMD_UPLOAD_COMMIT: upload(server, frame); return;
    case RIG_LINK_CMD_START:
        lock(server);
        reason = from_result(rig_runtime_start(rt));
        unlock(server);
        break;
    case RIG_LINK_CMD_DISARM:
        lock(server);
        reason = from_result(rig_runtime_disarm(rt));
        unlock(server);
        break;
    case RIG_LINK_CMD_RESET:
        lock(server);
        reason = from_result(rig_runtime_reset(rt));
        unlock(server);
        break;
    case RIG_LINK_CMD_STOP: reason = from_result(rig_runtime_request_stop(rt)); break;
    case RIG_LINK_CMD_HOLD: reason = from_result(rig_runtime_request_hold(rt)); break;
    case RIG_LINK_CMD_RESUME: reason = from_result(rig_runtime_resume(rt)); break;
    case RIG_LINK_CMD_FEED_OVERRIDE: {
        uint16_t value = rig_td_get_u16(frame->payload);
        reason = value > RIG_LINK_OVERRIDE_ONE ? RIG_LINK_BAD_PAYLOAD : RIG_LINK_OK;
        if (reason == RIG_LINK_OK) {
            rig_runtime_set_feed_override(rt, (double)value / (double)RIG_LINK_OVERRIDE_ONE);
        }
        break;
    }
    case RIG_LINK_CMD_TELEMETRY: server->telemetry_on = frame->payload[0] == 1; break;
    default: reason = RIG_LINK_UNKNOWN_COMMAND; break;
    }
    if (reason == RIG_LINK_OK) {
        send_status(server, sequence);
    } else {
        refuse(server, frame->type, reason, (uint32_t)rig_runtime_state(rt), sequence);
    }
}

/* Reads and decodes input until one frame has ended, or this poll's read is used up. */
static void serve_input(rig_link_server *server)
{
    bool may_read = true;
    for (;;) {
        if (server->rx_at == server->rx_filled) {
            if (!may_read) return;
            may_read = false;
            server->rx_filled = server->io.read(server->io.context, server->rx, sizeof server->rx);
            server->rx_at = 0;
            if (server->rx_filled == 0) return;
        }
        size_t consumed = 0;
        rig_link_reason reason;
        uint32_t detail;
        rig_link_decode_result result = rig_link_decoder_feed(
            &server->decoder, server->rx + server->rx_at, server->rx_filled - server->rx_at,
            &consumed, &server->frame, &reason, &detail);
        server->rx_at += consumed;
        if (result == RIG_LINK_DECODE_FRAME) {
            command(server, &server->frame);
            return;
        }
        if (result == RIG_LINK_DECODE_REFUSED) {
            refuse(server, server->frame.type, reason, detail, server->frame.sequence);
            return;
        }
    }
}

static void serve_commit(rig_link_server *server)
{
    rig_link_plan *plan = &server->plan;
    if (plan->state != RIG_LINK_PLAN_STATE_CHECKING || !tx_idle(server)) return;
    rig_link_plan_state state = rig_link_plan_check_step(plan);
    if (state == RIG_LINK_PLAN_STATE_CHECKING || !server->commit_reply_due) return;
    server->commit_reply_due = false;
    if (state == RIG_LINK_PLAN_STATE_VALID) {
        send_status(server, server->commit_sequence);
    } else {
        send_refusal(server, &plan->problem, server->commit_sequence);
    }
}

static void serve_telemetry(rig_link_server *server)
{
    rig_telemetry_record record;
    uint16_t joints = rig_runtime_config(server->rt)->joint_count;
    uint32_t budget = server->telemetry_on ? RIG_LINK_SERVER_TELEMETRY : RIG_TELEMETRY_CAPACITY;
    for (uint32_t k = 0; k < budget && tx_idle(server); k++) {
        if (!rig_runtime_pop_telemetry(server->rt, &record)) return;
        server->last_tick = record.tick;
        if (!server->telemetry_on) continue; /* nobody listens: drop it */
        rig_link_put_telemetry(&server->reply, &record, joints);
        send_frame(server, server->telemetry_sequence++);
    }
}

void rig_link_server_check_stored(rig_link_server *server, uint32_t size)
{
    server->commit_reply_due = false;
    rig_link_plan_check_stored(&server->plan, size, rig_runtime_config(server->rt));
}

void rig_link_server_poll(rig_link_server *server)
{
    flush(server);
    serve_commit(server);
    rig_link_plan_feed(&server->plan, server->rt, RIG_LINK_SERVER_FEED);
    if (tx_idle(server) && server->plan.state != RIG_LINK_PLAN_STATE_CHECKING) {
        serve_input(server);
    }
    serve_telemetry(server);
}

rig_result rig_link_server_queue(rig_link_server *server)
{
    if (rig_runtime_state(server->rt) != RIG_STATE_IDLE ||
        server->plan.state != RIG_LINK_PLAN_STATE_VALID) {
        return RIG_ERR_STATE;
    }
    queue(server);
    return RIG_OK;
}

rig_result rig_link_server_autostart(rig_link_server *server)
{
    if (rig_runtime_state(server->rt) != RIG_STATE_IDLE ||
        server->plan.state != RIG_LINK_PLAN_STATE_VALID) {
        return RIG_ERR_STATE;
    }
    server->telemetry_on = true;
    rig_result result = queue_and_arm(server);
    if (result == RIG_OK) {
        lock(server);
        result = rig_runtime_start(server->rt);
        unlock(server);
    }
    return result;
}

bool rig_link_server_idle(const rig_link_server *server)
{
    return tx_idle(server) && server->rt->telemetry.head == server->rt->telemetry.tail;
}
