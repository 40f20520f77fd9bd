/* The reference input generator on an STM32F405/407: boot, the checks before any motion, the
 * tick, and the main loop that feeds the plan from flash and serves the link.
 *
 * The HAL back-end is the image's (stm32f4_backend.h): the simulated servo or the CANopen
 * master, linked from one file each around this one.
 *
 * Contexts (rig_runtime.h): SysTick calls the back-end's per-period work (its clock; the
 * CANopen master's bring-up before the first tick) and rig_runtime_tick; the main loop does
 * everything else through the link server (firmware/link), which masks the tick around the
 * between-ticks calls (arm, start, disarm, reset). */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "rig_device_record.h"
#include "rig_divide.h"
#include "rig_link_server.h"
#include "rig_plan_check.h"
#include "rig_runtime.h"
#include "rig_stm32f4_layout.h"
#include "semihosting.h"
#include "stm32f4_backend.h"
#include "stm32f4_clock.h"
#include "stm32f4_console.h"
#include "stm32f4_flash.h"
#include "stm32f4_port.h"
#include "stm32f4_system_regs.h"
#include "stm32f4_tick.h"
#include "stm32f4_usart.h"
#include "stm32f4_watchdog.h"

_Static_assert(RIG_SAMPLE_FIFO_CAPACITY == RIG_STM32F4_SAMPLE_FIFO_CAPACITY,
               "rig-image checks plans against RIG_STM32F4_SAMPLE_FIFO_CAPACITY");
_Static_assert(RIG_STM32_SYSCLK_HZ == RIG_STM32F4_CORE_HZ,
               "rig-image checks periods against RIG_STM32F4_CORE_HZ");

/* 2 Mbaud: 84 MHz / 16 / 2 000 000 divides exactly (BRR 42), and common USB serial bridges
 * (FT232H, CP2102N) take it. A 3-joint telemetry record (136 bytes framed) then takes 0.68 ms,
 * inside a 1 ms tick; 6 joints (about 230 bytes) do not fit and drop records, which the host
 * sees as gaps in the tick numbers (docs/firmware.md). */
#define LINK_BAUD 2000000u
#define WATCHDOG_MS 100u

/* How the image ends under an emulator (the semihosting exit code; docs/firmware.md). On a
 * board the generator stays up instead, outputs safe, for the link to ask why. */
typedef enum generator_exit {
    EXIT_DONE = 0,
    EXIT_STOPPED = 1,
    EXIT_FAULT = 2,
    EXIT_PLAN_REFUSED = 3,
    EXIT_DEVICE_REFUSED = 4,
    EXIT_BOOT_FAILED = 5,
    EXIT_FATAL = 6,
    EXIT_BACKEND_NOT_READY = 7
} generator_exit;

static rig_runtime runtime;
static rig_hal backend_hal; /* rig_backend_init's: what the timing wrappers call */
static bool emulated;
static volatile bool ticking;
static volatile uint32_t ticks_run;

/* The cost of the ticks that played the plan (RUNNING): the whole tick, and the runtime's part
 * without the HAL's calls (the back-end's). */
static rig_tick_cost tick_cost, runtime_cost;
static rig_tick_cost any_state_cost; /* every tick from the start, whatever the state */
/* TIM2 counts from one tick's entry to the next's, over the first PERIOD_PROBE_TICKS, while
 * the main loop does not sleep: under QEMU's -icount sleep=off a WFI warps virtual time (the
 * ticks then read 2 ms apart at a 1 ms period), so the period is measured without it. */
#define PERIOD_PROBE_TICKS 20u
static rig_tick_cost tick_interval;
static uint32_t last_entry;
static uint32_t hal_counts; /* of the tick under way */

static int timed_read_feedback(void *context, rig_hal_feedback *feedback)
{
    uint32_t begin = rig_stm32f4_tick_cost_now();
    (void)context;
    int r = backend_hal.ops->read_feedback(backend_hal.context, feedback);
    hal_counts += rig_stm32f4_tick_cost_now() - begin;
    return r;
}

static int timed_write_command(void *context, const rig_hal_command *command)
{
    uint32_t begin = rig_stm32f4_tick_cost_now();
    (void)context;
    int r = backend_hal.ops->write_command(backend_hal.context, command);
    hal_counts += rig_stm32f4_tick_cost_now() - begin;
    return r;
}

static const rig_hal_ops timed_ops = {timed_read_feedback, timed_write_command};

void rig_port_tick_handler(void)
{
    rig_backend_count_tick(ticking);
    if (ticking) {
        hal_counts = 0u;
        uint32_t begin = rig_stm32f4_tick_cost_now();
        if (ticks_run != 0u && ticks_run <= PERIOD_PROBE_TICKS) {
            rig_stm32f4_tick_cost_add(&tick_interval, begin - last_entry);
        }
        last_entry = begin;
        rig_runtime_tick(&runtime);
        uint32_t cost = rig_stm32f4_tick_cost_now() - begin;
        rig_stm32f4_tick_cost_add(&any_state_cost, cost);
        if (runtime.state == RIG_STATE_RUNNING) {
            rig_stm32f4_tick_cost_add(&tick_cost, cost);
            rig_stm32f4_tick_cost_add(&runtime_cost, cost - hal_counts);
        }
        ticks_run++;
    }
}

static void report_last_fatal(void);

/* The link to the host (firmware/link, docs/serial-link.md) on USART1, its plan partition in
 * flash. The server owns the plan feed and the telemetry ring. */
static rig_link_server link;
static uint32_t tick_mask, lock_depth;

static size_t link_read(void *context, uint8_t *data, size_t size)
{
    (void)context;
    size_t n = 0;
    while (n < size && rig_usart_read(&rig_usart_link, &data[n])) n++;
    return n;
}

static size_t link_write(void *context, const uint8_t *data, size_t size)
{
    (void)context;
    size_t n = rig_usart_write(&rig_usart_link, data, size);
    rig_usart_poll_tx(&rig_usart_link);
    return n;
}

/* The tick masked (PRIMASK, which masks the USART interrupts too, for microseconds). A depth
 * count, so that a nested lock would not leave it masked for good. */
static void link_lock(void *context)
{
    (void)context;
    uint32_t mask = rig_stm32f4_mask_tick();
    if (lock_depth++ == 0u) tick_mask = mask;
}

static void link_unlock(void *context)
{
    (void)context;
    if (lock_depth > 0u && --lock_depth == 0u) rig_stm32f4_unmask_tick(tick_mask);
}

static stm32f4_flash flash;
static uint32_t erased_sectors; /* bit s: sector s erased since the upload began */

/* An upload's begin: the partition's first sector at once (the old plan is gone), the others
 * as the upload reaches them, so a small plan erases little (each 128 KB sector stalls the
 * core for 1-2 s: the link takes uploads only while nothing moves). */
/* The watchdog around an erase: the core (the tick with it) stalls 1-2 s per sector, up to
 * 4 s on a bad part; 100 ms would reset it half way. */
#define ERASE_WATCHDOG_MS 8000u

static int erase_sector(unsigned sector)
{
    uint32_t status;
    if (erased_sectors & (1u << sector)) return 0;
    rig_stm32f4_watchdog_start(ERASE_WATCHDOG_MS);
    stm32f4_flash_result r = stm32f4_flash_erase_sector(&flash, sector, &status);
    rig_stm32f4_watchdog_start(WATCHDOG_MS);
    if (r != STM32F4_FLASH_OK) return -1;
    erased_sectors |= 1u << sector;
    return 0;
}

static int store_erase(void *context)
{
    (void)context;
    erased_sectors = 0u;
    return erase_sector(RIG_PLAN_FIRST_SECTOR);
}

static int store_write(void *context, uint32_t offset, const uint8_t *data, uint32_t size)
{
    (void)context;
    if (size == 0u || offset > RIG_PLAN_SIZE || size > RIG_PLAN_SIZE - offset) return -1;
    uint32_t address = RIG_PLAN_ADDRESS + offset;
    for (int s = stm32f4_flash_sector_of(address);
         s <= stm32f4_flash_sector_of(address + size - 1u); s++) {
        if (erase_sector((unsigned)s) != 0) return -1;
    }
    uint32_t status;
    return stm32f4_flash_program(&flash, address, data, size, &status) == STM32F4_FLASH_OK ? 0
                                                                                          : -1;
}

static int store_read(void *context, uint32_t offset, uint8_t *data, uint32_t size)
{
    (void)context;
    if (offset > RIG_PLAN_SIZE || size > RIG_PLAN_SIZE - offset) return -1;
    memcpy(data, (const uint8_t *)RIG_PLAN_ADDRESS + offset, size);
    return 0;
}

static void serve(void)
{
    rig_link_server_poll(&link);
    rig_usart_poll_tx(&rig_usart_link);
    rig_console_poll();
}

/* The end of the generator's work: under an emulator, the exit code. On a board this is reached
 * only before the runtime's tick starts (a refused clock, record or plan, a back-end that did
 * not come up): nothing has moved, and the console is drained until a person resets the
 * part. */
__attribute__((noreturn)) static void finish(generator_exit code)
{
    /* Every queued telemetry record reaches the wire (the tick is stopped). */
    for (uint32_t i = 0; i < 1000000u && (!rig_usart_tx_idle(&rig_usart_link) ||
                                          (link.rt != NULL && !rig_link_server_idle(&link)));
         i++) {
        if (link.rt != NULL) rig_link_server_poll(&link);
        rig_usart_poll_tx(&rig_usart_link);
    }
    rig_console_flush_blocking("");
    if (emulated) rig_semihosting_exit((uint32_t)code);
    for (;;) {
        rig_console_poll();
        __asm volatile("wfi");
    }
}

static void report_record_error(rig_record_result result, const rig_record_error *error)
{
    rig_console_text("device record refused: ");
    rig_console_text(rig_record_result_name(result));
    if (result == RIG_RECORD_ERR_FIELD) {
        rig_console_text(": ");
        if (error->joint >= 0) {
            rig_console_text("joint ");
            rig_console_u32((uint32_t)error->joint + 1u);
            rig_console_text(" ");
        }
        rig_console_text("field '");
        rig_console_text(error->field);
        rig_console_text("'");
    }
    rig_console_text("\r\n");
}

static void report_plan(const rig_plan_report *p)
{
    if (p->verdict == RIG_PLAN_OK) {
        rig_console_text("plan: ");
        rig_console_u32(p->header.sample_count);
        rig_console_text(" samples of ");
        rig_console_u32(p->header.joint_count);
        rig_console_text(" joints, period ");
        rig_console_u32(p->header.period_ns);
        rig_console_text(" ns, stop reserve ");
        rig_console_u32(p->header.stop_samples);
        rig_console_text(", ");
        rig_console_u32((uint32_t)p->length);
        rig_console_text(" bytes: valid\r\n");
        return;
    }
    rig_console_text("plan refused: ");
    rig_console_text(rig_plan_verdict_name(p->verdict));
    switch (p->verdict) {
    case RIG_PLAN_FORMAT:
        rig_console_text(": ");
        rig_console_text(rig_td_result_text(p->format_error));
        rig_console_text(" at byte ");
        rig_console_u32((uint32_t)p->error_offset);
        if (p->error_field) {
            rig_console_text(" (");
            rig_console_text(p->error_field);
            rig_console_text(")");
        }
        break;
    case RIG_PLAN_DEVICE:
        rig_console_text(": ");
        rig_console_text(rig_td_result_text(p->format_error));
        if (p->format_error == RIG_TD_ERR_LIMIT_MISMATCH) {
            rig_console_text(" at joint ");
            rig_console_u32(p->joint + 1u);
        }
        break;
    case RIG_PLAN_SAMPLE:
        rig_console_text(": sample ");
        rig_console_u32(p->sample.sample);
        rig_console_text(" joint ");
        rig_console_i32(p->sample.joint + 1);
        rig_console_text(": ");
        rig_console_text(rig_sample_verdict_name(p->sample.verdict));
        rig_console_text(", found ");
        rig_console_decimal(p->sample.value);
        rig_console_text(", limit ");
        rig_console_decimal(p->sample.limit);
        break;
    case RIG_PLAN_EVENTS:
        rig_console_text(": the plan has ");
        rig_console_u32(p->header.event_count);
        rig_console_text(", the runtime holds ");
        rig_console_u32(RIG_EVENT_CAPACITY);
        break;
    case RIG_PLAN_RESERVE:
        rig_console_text(": the plan names ");
        rig_console_u32(p->header.stop_samples);
        rig_console_text(" samples, the FIFO holds ");
        rig_console_u32(p->fifo_capacity - 1u);
        break;
    case RIG_PLAN_OK:
        break;
    }
    rig_console_text("\r\n");
}

static void report_cost(const char *what, const rig_tick_cost *cost)
{
    if (cost->ticks == 0u) return;
    rig_console_text(what);
    rig_console_text(", TIM2 counts (");
    rig_console_text(emulated ? "instructions" : "2 core cycles each");
    rig_console_text("): min ");
    rig_console_u32(cost->min);
    rig_console_text(", mean ");
    rig_console_u32((uint32_t)rig_divide_u64(cost->sum, cost->ticks, NULL));
    rig_console_text(", max ");
    rig_console_u32(cost->max);
    rig_console_text(" over ");
    rig_console_u32(cost->ticks);
    rig_console_text(" ticks\r\n");
}

static void report_final(void)
{
    rig_state state = rig_runtime_state(&runtime);
    rig_console_text("final: ");
    rig_console_text(rig_state_name(state));
    if (state == RIG_STATE_FAULT) {
        rig_console_text(" (");
        rig_console_text(rig_fault_name(rig_runtime_fault(&runtime)->reason));
        rig_console_text(")");
    }
    rig_console_text(" at tick ");
    rig_console_u32(runtime.tick);
    rig_console_text(", samples played ");
    rig_console_u32(rig_runtime_samples_played(&runtime));
    rig_console_text(", telemetry dropped ");
    rig_console_u32(runtime.telemetry.dropped);
    rig_console_text("\r\n");
    report_cost("tick cost while running", &tick_cost);
    report_cost("runtime without the HAL", &runtime_cost);
    report_cost("tick cost in every state", &any_state_cost);
    /* Under QEMU -icount shift=0 a TIM2 count is 1 ns: the period as the board ran it. */
    report_cost("tick period over the first ticks", &tick_interval);
}

/* The plan check at boot. Its reader (2 KB) lives on the stack, which the boot's deeper
 * device record check needs anyway, instead of in static RAM for the whole run. */
static __attribute__((noinline)) void check_stored_plan(const rig_device_config *device,
                                                        rig_plan_report *plan)
{
    rig_td_reader reader;
    rig_plan_check(&reader, (const uint8_t *)RIG_PLAN_ADDRESS, RIG_PLAN_SIZE, device,
                   RIG_SAMPLE_FIFO_CAPACITY, plan);
}

/* The device record, the runtime and the back-end set up, the stored plan checked, the tick
 * started and the outputs' side brought up; every refusal ends here (finish). Returns whether
 * the record asks to autostart a valid stored plan. The record (1,240 B, decoded into the
 * runtime's and the back-end's own copies) and the plan's report live on this function's
 * stack, not in static RAM: it has returned before the main loop runs, which reuses it. */
static __attribute__((noinline)) bool boot(bool may_autostart)
{
    rig_device_record record;
    rig_record_error record_error;
    rig_record_result got = rig_device_record_decode(
        (const uint8_t *)RIG_DEVICE_RECORD_ADDRESS, RIG_DEVICE_RECORD_SIZE, &record, &record_error);
    if (got != RIG_RECORD_OK) {
        report_record_error(got, &record_error);
        finish(EXIT_DEVICE_REFUSED);
    }
    if (record.hal != rig_backend_record_hal) {
        rig_console_text("device record refused: this image drives the ");
        rig_console_text(rig_backend_name);
        rig_console_text(" only\r\n");
        finish(EXIT_DEVICE_REFUSED);
    }
    const char *why = "";
    if (rig_backend_init(&record, &backend_hal, &why) != 0) {
        rig_console_text("device record refused: ");
        rig_console_text(why);
        rig_console_text("\r\n");
        finish(EXIT_DEVICE_REFUSED);
    }
    /* The compensator as the record carries it, designed by rig-image: no design here. */
    if (rig_runtime_init_designed(&runtime, &record.device, record.compensator,
                                  (rig_hal){.ops = &timed_ops, .context = NULL}) != RIG_OK) {
        rig_console_text("device record refused: the runtime cannot use it\r\n");
        finish(EXIT_DEVICE_REFUSED);
    }
    rig_console_text("device: ");
    rig_console_u32(record.device.joint_count);
    rig_console_text(" joints, ");
    rig_console_text(rig_backend_name);
    rig_console_text(", model '");
    rig_console_text(record.device.robot_model);
    rig_console_text("'\r\n");

    flash = (stm32f4_flash){.regs = (stm32f4_flash_regs *)STM32F4_FLASH_REGS_BASE,
                            .memory = (volatile uint8_t *)STM32F4_FLASH_MEMORY_BASE,
                            .wait_polls = 0u, .on_wait = NULL, .user = NULL};
    const rig_link_io io = {link_read, link_write, link_lock, link_unlock, NULL};
    const rig_link_store store = {RIG_PLAN_SIZE, store_erase, store_write, store_read, NULL};
    rig_link_server_init(&link, &runtime, &io, &store);

    rig_plan_report plan;
    check_stored_plan(&record.device, &plan);
    report_plan(&plan);
    if (plan.verdict == RIG_PLAN_OK) {
        /* The link's own check of the stored plan, which makes it armable: run to its end now,
         * before the tick (it reads the partition in small steps, one per poll). */
        rig_link_server_check_stored(&link, (uint32_t)plan.length);
        while (link.plan.state == RIG_LINK_PLAN_STATE_CHECKING) rig_link_server_poll(&link);
    } else if (emulated) {
        finish(EXIT_PLAN_REFUSED);
    }
    /* On a board a refused plan leaves the generator waiting for one over the link. */
    if (plan.verdict == RIG_PLAN_OK && (record.flags & RIG_RECORD_FLAG_AUTOSTART) &&
        may_autostart) {
        (void)rig_link_server_queue(&link); /* arming after the first tick then takes little */
    }

    if (rig_stm32f4_tick_start(RIG_STM32_SYSCLK_HZ, record.device.period_ns) != 0) {
        rig_console_text("the period cannot be made from the core clock\r\n");
        finish(EXIT_BOOT_FAILED);
    }
    /* The outputs' side (the bus and its drives) comes up with SysTick running, as its clock,
     * and before the runtime's first tick: a back-end that does not come up never arms. */
    if (rig_backend_start(&why) != 0) {
        rig_stm32f4_tick_stop();
        rig_console_text(rig_backend_name);
        rig_console_text(" not ready: ");
        rig_console_text(why);
        rig_console_text(": not armed\r\n");
        finish(EXIT_BACKEND_NOT_READY);
    }
    /* Autostart plays the plan checked at boot, never one a host uploads later. */
    return (record.flags & RIG_RECORD_FLAG_AUTOSTART) != 0u && plan.verdict == RIG_PLAN_OK;
}

int main(void)
{
    rig_clock clock = rig_stm32f4_clock_init();
    emulated = clock.status == RIG_CLOCK_EMULATED;
    rig_reset_cause reset = rig_stm32f4_reset_cause();
    rig_console_init(clock.apb1_hz, !emulated);
    static uint8_t link_rx_ring[RIG_USART_RX_RING];
    rig_usart_init(&rig_usart_link, USART1_BASE, clock.apb2_hz, LINK_BAUD, link_rx_ring, !emulated);
    rig_console_text("rig generator, STM32F405: clock ");
    rig_console_text(rig_clock_status_name(clock.status));
    rig_console_text("; reset by ");
    rig_console_text(rig_reset_cause_name(reset));
    rig_console_text("\r\n");
    report_last_fatal();
    if (clock.status != RIG_CLOCK_PLL && clock.status != RIG_CLOCK_EMULATED) {
        finish(EXIT_BOOT_FAILED);
    }
    /* A reset in the middle of a motion must not start it over from its first sample: only a
     * power-on or the reset pin (or an emulator, which has no reset flags) may autostart. */
    bool may_autostart = reset == RIG_RESET_POWER_ON || reset == RIG_RESET_UNKNOWN;
    bool autostart = boot(may_autostart);
    rig_stm32f4_tick_cost_start(&tick_cost);
    runtime_cost = any_state_cost = tick_interval = tick_cost;
    ticking = true;
    rig_stm32f4_watchdog_start(WATCHDOG_MS);
    uint32_t ticks_seen = ticks_run;

    bool started = false, reported = false;
    if (autostart && !may_autostart) {
        rig_console_text("autostart refused after a reset by ");
        rig_console_text(rig_reset_cause_name(reset));
        rig_console_text(": waiting for the host\r\n");
        autostart = false;
    } else if (!autostart) {
        rig_console_text("waiting for the host (no autostart)\r\n");
    }
    for (;;) {
        serve();
        uint32_t now = ticks_run;
        if (now != ticks_seen) {
            /* Only a running tick keeps the watchdog from resetting the generator. */
            rig_stm32f4_watchdog_refresh();
            ticks_seen = now;
        }
        rig_state state = rig_runtime_state(&runtime);
        if (!started && autostart && rig_runtime_has_feedback(&runtime)) {
            started = true;
            rig_result r = rig_link_server_autostart(&link);
            rig_console_text(r == RIG_OK ? "autostart: running\r\n" : "autostart: refused\r\n");
        }
        bool ended = state == RIG_STATE_DONE || state == RIG_STATE_STOPPED ||
                     state == RIG_STATE_FAULT;
        if (ended && !reported) {
            /* Once per motion, however it was started (autostart or the host). */
            reported = true;
            if (emulated && started) {
                /* An autostarted run is over (a host-driven one ends when its host ends the
                 * emulator): stop the tick so that the telemetry ends, send it all. */
                ticking = false;
                report_final();
                finish(state == RIG_STATE_DONE      ? EXIT_DONE
                       : state == RIG_STATE_STOPPED ? EXIT_STOPPED
                                                    : EXIT_FAULT);
            }
            /* On a board the tick goes on: it holds the joints where the motion ended. */
            report_final();
        }
        reported = reported && ended; /* a reset by the host starts the next motion */
        /* Until the next interrupt: the tick (every period) or a byte of the link. Under
         * QEMU's -icount sleep=off this also skips the idle time (after the period probe). */
        if (ticks_run > PERIOD_PROBE_TICKS) __asm volatile("wfi");
    }
}

/* The outputs' safe state: the back-end's (stm32f4_backend.h). The simulated servo has none
 * to take; the CANopen master leaves the bus; a board with the DAC back-end would write 0 V
 * (stm32f4_servo_hal_safe) and drop the amplifiers' enable line, before anything else
 * (docs/firmware.md). */
static void safe_outputs(void)
{
    rig_backend_safe();
}

/* What the last fatal path saw, kept across the reset (stm32f405.ld's .noinit). */
#define FATAL_MAGIC 0x46415441u /* "FATA" */
typedef struct last_fatal {
    uint32_t magic;
    const char *what; /* a literal in this firmware's flash */
    uint32_t detail;
} last_fatal;
__attribute__((section(".noinit"))) static last_fatal fatal_record;

static void report_last_fatal(void)
{
    if (fatal_record.magic != FATAL_MAGIC) return;
    fatal_record.magic = 0u;
    const char *what = fatal_record.what;
    bool in_flash = (uintptr_t)what >= RIG_FIRMWARE_ADDRESS &&
                    (uintptr_t)what < RIG_FIRMWARE_ADDRESS + RIG_FIRMWARE_SIZE;
    rig_console_text("the last boot ended in a fatal error: ");
    rig_console_text(in_flash ? what : "(unreadable)");
    rig_console_text(" ");
    rig_console_hex(fatal_record.detail);
    rig_console_text("\r\n");
}

void rig_port_fatal(const char *what, uint32_t detail)
{
    /* The tick masked for good (from thread mode it could still run, against outputs already
     * safe), and the watchdog started before anything else: the end is a reset even where it
     * had not started yet (a fault at boot), or where the outputs' safe state below hangs or
     * faults (a fault there enters here again: it skips them; a fault inside a fault handler
     * locks the core up, which the watchdog ends). */
    (void)rig_stm32f4_mask_tick();
    rig_stm32f4_watchdog_start(WATCHDOG_MS);
    static bool entered;
    bool again = entered;
    entered = true;
    /* Nothing more reaches a servo: the outputs first, then the tick. */
    if (!again) safe_outputs();
    ticking = false;
    rig_stm32f4_tick_stop();
    fatal_record = (last_fatal){FATAL_MAGIC, what, detail};
    char hex[11];
    rig_console_hex_text(detail, hex);
    rig_console_fatal("\r\nfatal: ");
    rig_console_flush_blocking(what);
    rig_console_flush_blocking(" ");
    rig_console_flush_blocking(hex);
    rig_console_flush_blocking("\r\n");
    if (emulated) rig_semihosting_exit(EXIT_FATAL);
    for (;;) {
        /* The watchdog resets the part; the next boot reports the record above. */
    }
}
