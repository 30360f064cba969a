/* The hardware-in-the-loop image: the controller on its board, served over a UART (protocol in docs/embedded.md). */
#include <string.h>

#include "dacpaint/assert.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/link.h"
#include "dacpaint/reactive.h"
#include "hil_board.h"

/*
 * Capacities (mk/cross.mk sets them per target): the M0 class holds the default cerebellum and up to
 * DP_HIL_MAX_REPLICAS replicas in its 8 KiB budget; the larger parts hold the core's maximum.
 */
#ifndef DP_HIL_MAX_REPLICAS
#define DP_HIL_MAX_REPLICAS DP_CEREB_MAX_REPLICAS
#endif
#define MAX_BASES (DP_CEREB_N_CS * DP_HIL_MAX_REPLICAS)
#define MAX_DELAY DP_CEREB_MAX_DELAY
/* dp_cereb_save_size at the capacities (cereb_save.c: header, config, bases, history, stats, CRC). */
#define MAX_IMAGE                                                                                                      \
    (DP_CEREB_SAVE_HEADER_BYTES + 4u * DP_CEREB_N_CS + 4u * DP_HIL_MAX_REPLICAS + 12u + 20u * MAX_BASES +              \
     5u * MAX_DELAY + 16u + 4u)
/* Host silence after which a running board holds: no movement until the host says RESUME. */
#define WATCHDOG_MS 1000u
/* Painted into the free stack at start; the first word found changed marks the high-water mark. */
#define STACK_PAINT 0xA5A5A5A5u

/* A build identifier over the core's sources, given by the make rule; both sides compare it in HELLO. */
#ifndef DP_CORE_ID
#error "DP_CORE_ID: build this file through mk/cross.mk"
#endif

extern uint32_t __data_start[], __bss_end[];

typedef struct {
    dp_ctrl_t ctrl;
    dp_cereb_basis_t basis[MAX_BASES];
    uint8_t cs_ring[MAX_DELAY];
    int32_t cr_ring[MAX_DELAY];
    uint8_t image[MAX_IMAGE]; /* the learned state, loaded before a run and saved after it */
    uint16_t image_total, image_got, save_len;
    uint8_t configured, running, held;
    uint16_t last_seq, holds;
    uint32_t config_hash;
    dp_link_command_t last_cmd; /* resent, unchanged, when the host repeats a sequence number */
    dp_link_stats_t stats;
    dp_link_rx_t rx;
    dp_link_frame_t frame;
    uint8_t payload[DP_LINK_MAX_PAYLOAD];
    uint8_t tx[DP_LINK_MAX_WIRE];
} board_t;

static board_t board;

/* A broken invariant in the core: the board stops answering, and the host's timeouts report a silent board. */
void dp_assert_failed(const char *file, int line, const char *expr)
{
    (void)file;
    (void)line;
    (void)expr;
    for (;;)
        ;
}

static void send(uint8_t type, uint16_t seq, const uint8_t *payload, size_t len)
{
    const size_t n = dp_link_encode(type, seq, payload, len, board.tx, sizeof board.tx);
    for (size_t i = 0; i < n; ++i)
        dp_hil_uart_put(board.tx[i]);
}

static void reply(const dp_link_frame_t *f, size_t len)
{
    send((uint8_t)(f->type | DP_LINK_REPLY), f->seq, board.payload, len);
}

static void error(const dp_link_frame_t *f, dp_link_err_t code, unsigned detail)
{
    const uint8_t p[3] = {(uint8_t)code, (uint8_t)detail, f->type};
    send(DP_LINK_ERROR, f->seq, p, sizeof p);
}

static void stack_paint(void)
{
    volatile uint32_t here = 0;
    uint32_t *p = (uint32_t *)dp_hil_stack_low();
    uint32_t *const end = (uint32_t *)((uintptr_t)&here - 64u); /* leave this frame and its callees' margin alone */
    while (p < end)
        *p++ = STACK_PAINT;
}

static uint16_t stack_used(void)
{
    const uint32_t *p = (const uint32_t *)dp_hil_stack_low();
    const uint32_t *const top = (const uint32_t *)dp_hil_stack_top();
    while (p < top && *p == STACK_PAINT)
        ++p;
    return (uint16_t)((uintptr_t)top - (uintptr_t)p);
}

static void on_hello(const dp_link_frame_t *f)
{
    dp_link_hello_t h;
    memset(&h, 0, sizeof h);
    h.core_id = DP_CORE_ID;
    h.target = dp_hil_target;
    h.flags = (uint8_t)((board.configured ? DP_LINK_F_CONFIGURED : 0u) | (board.running ? DP_LINK_F_RUNNING : 0u) |
                        (board.held ? DP_LINK_F_HELD : 0u));
    h.last_seq = board.last_seq;
    h.config_hash = board.configured ? board.config_hash : 0u;
    h.max_replicas = DP_HIL_MAX_REPLICAS;
    h.max_delay = MAX_DELAY;
    h.max_image = MAX_IMAGE;
    h.watchdog_ms = WATCHDOG_MS;
    h.stack_used = stack_used();
    h.holds = board.holds;
    reply(f, dp_link_put_hello(&h, board.payload));
}

static void on_config(const dp_link_frame_t *f)
{
    dp_cereb_config_t cc;
    dp_reactive_config_t rc;
    uint8_t adaptive;
    uint16_t image_bytes;
    board.configured = board.running = board.held = 0;
    if (dp_link_get_config(f->payload, f->len, &cc, &rc, &adaptive, &image_bytes) != DP_OK) {
        error(f, DP_LINK_ERR_LENGTH, 0);
        return;
    }
    if (cc.n_replicas > DP_HIL_MAX_REPLICAS || cc.delay > MAX_DELAY || image_bytes > MAX_IMAGE) {
        error(f, DP_LINK_ERR_CAPACITY, 0);
        return;
    }
    const dp_cereb_mem_t mem = {board.basis, MAX_BASES, board.cs_ring, board.cr_ring, MAX_DELAY};
    const dp_status_t st = dp_ctrl_init(&board.ctrl, &cc, mem, &rc, adaptive);
    if (st != DP_OK) {
        error(f, DP_LINK_ERR_CONFIG, st);
        return;
    }
    board.config_hash = dp_link_config_hash(&cc, &rc, adaptive, image_bytes);
    board.image_total = image_bytes;
    board.image_got = 0;
    board.last_seq = 0;
    board.configured = image_bytes == 0;
    dp_link_put_u32(board.payload, board.config_hash);
    reply(f, 4);
}

static void on_load(const dp_link_frame_t *f)
{
    uint16_t off, total;
    const uint8_t *data;
    size_t n;
    if (dp_link_get_chunk(f->payload, f->len, &off, &total, &data, &n) != DP_OK || total != board.image_total) {
        error(f, DP_LINK_ERR_LENGTH, 0);
        return;
    }
    if (board.image_total == 0 || off > board.image_got) {
        error(f, DP_LINK_ERR_STATE, 0);
        return;
    }
    if (!board.configured) { /* a repeated chunk (its acknowledgement was lost) is taken again, unchanged */
        memcpy(board.image + off, data, n);
        if (off + n > board.image_got)
            board.image_got = (uint16_t)(off + n);
        if (board.image_got == total) {
            const dp_status_t st = dp_cereb_load(&board.ctrl.cereb, board.image, total);
            if (st != DP_OK) {
                board.image_got = 0;
                {
                    error(f, DP_LINK_ERR_IMAGE, st);
                    return;
                }
            }
            board.configured = 1;
        }
    }
    dp_link_put_u16(board.payload, board.image_got);
    reply(f, 2);
}

static void on_sensor(const dp_link_frame_t *f, uint32_t t0)
{
    dp_link_sensor_t s;
    if (dp_link_get_sensor(f->payload, f->len, &s) != DP_OK) {
        error(f, DP_LINK_ERR_LENGTH, 0);
        return;
    }
    if (!board.configured) {
        error(f, DP_LINK_ERR_STATE, 0);
        return;
    }
    if (board.held) { /* the watchdog fired: no movement until the host has shaken hands again */
        dp_link_command_t hold;
        memset(&hold, 0, sizeof hold);
        hold.status = DP_LINK_CMD_HOLD;
        reply(f, dp_link_put_command(&hold, board.payload));
        return;
    }
    const uint16_t next = (uint16_t)(board.last_seq + 1u);
    if (f->seq == next) {
        if (s.set_home)
            (void)dp_reactive_set_home(&board.ctrl.reactive, s.home_q24); /* refused outside the area, as on the host */
        dp_ctrl_step(&board.ctrl, &s.in, &board.last_cmd.out);
        board.last_cmd.status = DP_LINK_CMD_STEP;
        board.last_seq = next;
        board.running = 1;
    } else if (!(board.running && f->seq == board.last_seq)) {
        {
            error(f, DP_LINK_ERR_SEQ, 0);
            return;
        }
    }
    reply(f, dp_link_put_command(&board.last_cmd, board.payload));
    if (f->seq == next) {
        const uint32_t dt = dp_hil_ticks() - t0;
        ++board.stats.steps;
        board.stats.ticks_sum = board.stats.ticks_sum + dt < dt ? UINT32_MAX : board.stats.ticks_sum + dt;
        if (dt > board.stats.ticks_max)
            board.stats.ticks_max = dt;
    }
}

static void on_save(const dp_link_frame_t *f)
{
    if (f->len != 2) {
        error(f, DP_LINK_ERR_LENGTH, 0);
        return;
    }
    if (!board.configured) {
        error(f, DP_LINK_ERR_STATE, 0);
        return;
    }
    const uint16_t off = dp_link_get_u16(f->payload);
    if (off == 0) /* the image is taken once, at the first chunk: no step runs while the host reads it */
        board.save_len = (uint16_t)dp_cereb_save(&board.ctrl.cereb, board.image, sizeof board.image);
    if (off > board.save_len) {
        error(f, DP_LINK_ERR_STATE, 0);
        return;
    }
    const size_t left = (size_t)board.save_len - off;
    const size_t n = left < DP_LINK_CHUNK ? left : DP_LINK_CHUNK;
    reply(f, dp_link_put_chunk(off, board.save_len, board.image + off, n, board.payload));
}

static void on_resume(const dp_link_frame_t *f)
{
    if (f->len != 2) {
        error(f, DP_LINK_ERR_LENGTH, 0);
        return;
    }
    if (dp_link_get_u16(f->payload) != board.last_seq || !board.configured) {
        error(f, DP_LINK_ERR_SEQ, 0);
        return;
    }
    board.held = 0;
    dp_link_put_u16(board.payload, board.last_seq);
    reply(f, 2);
}

static void on_stats(const dp_link_frame_t *f)
{
    board.stats.ticks_per_ms = dp_hil_ticks_per_ms;
    board.stats.stack_used = stack_used();
    board.stats.ram_static = (uint16_t)((uintptr_t)__bss_end - (uintptr_t)__data_start);
    reply(f, dp_link_put_stats(&board.stats, board.payload));
}

static void serve(const dp_link_frame_t *f, uint32_t t0)
{
    switch (f->type) {
    case DP_LINK_HELLO:
        on_hello(f);
        return;
    case DP_LINK_CONFIG:
        on_config(f);
        return;
    case DP_LINK_LOAD:
        on_load(f);
        return;
    case DP_LINK_SENSOR:
        on_sensor(f, t0);
        return;
    case DP_LINK_SAVE:
        on_save(f);
        return;
    case DP_LINK_RESUME:
        on_resume(f);
        return;
    case DP_LINK_STATS:
        on_stats(f);
        return;
    default: {
        error(f, DP_LINK_ERR_TYPE, 0);
        return;
    }
    }
}

int main(void)
{
    stack_paint();
    dp_hil_board_init();
    dp_link_rx_init(&board.rx);
    const uint32_t watchdog_ticks = WATCHDOG_MS * dp_hil_ticks_per_ms;
    uint32_t last_rx = dp_hil_ticks();
    for (;;) {
        const uint32_t now = dp_hil_ticks();
        const int c = dp_hil_uart_get();
        if (c < 0) {
            if (board.running && !board.held && now - last_rx > watchdog_ticks) {
                board.held = 1;
                ++board.holds;
            }
            continue;
        }
        if (dp_link_rx_byte(&board.rx, (uint8_t)c, &board.frame)) {
            last_rx = now;
            serve(&board.frame, now);
        }
    }
}
