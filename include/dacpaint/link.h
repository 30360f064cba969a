/* The serial link between the simulated plant and a board's controller: CRC-32, COBS frames and messages. */
#ifndef DACPAINT_LINK_H
#define DACPAINT_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "dacpaint/cereb.h"
#include "dacpaint/crc32.h"
#include "dacpaint/ctrl.h"
#include "dacpaint/reactive.h"
#include "dacpaint/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Freestanding, integers only, caller-owned buffers: the same code frames
 * bytes on the host (src/experiment/hil.c) and on the board (firmware/hil_main.c).
 * Layout, state machine and timeouts: docs/embedded.md, "Hardware in the loop".
 */

/* ---- COBS (Cheshire & Baker 1999): a frame never contains 0x00, which ends it on the wire ---- */

/* Worst-case encoded size of n bytes: one code byte per 254 data bytes, plus the first. */
#define DP_COBS_MAX(n) ((n) + (n) / 254u + 1u)

/* Encodes n bytes into out (cap bytes, no delimiter written); the encoded length, or 0 when cap is too small. */
size_t dp_cobs_encode(const uint8_t *in, size_t n, uint8_t *out, size_t cap);
/* Decodes n encoded bytes (no delimiter) into out; the decoded length, or 0 when malformed or cap is too small. */
size_t dp_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap);

/* ---- Frames: version, type, sequence number, payload, CRC-32; COBS-encoded, then one 0x00 ---- */

#define DP_LINK_VERSION 3u      /* 3: the skin's push, the border's side and the correction travel (issue #23) */
#define DP_LINK_HEADER_BYTES 4u /* version u8, type u8, seq u16 */
#define DP_LINK_MAX_PAYLOAD 240u
#define DP_LINK_MAX_RAW (DP_LINK_HEADER_BYTES + DP_LINK_MAX_PAYLOAD + 4u)
/* The most bytes a frame takes on the wire, its delimiter included. */
#define DP_LINK_MAX_WIRE (DP_COBS_MAX(DP_LINK_MAX_RAW) + 1u)

/* Message types: requests from the host (0x0_), replies from the board (0x8_ = request | 0x80). */
typedef enum {
    DP_LINK_HELLO = 0x01,  /* host's core id; reply: the board's identity and state */
    DP_LINK_CONFIG = 0x02, /* the controller's fixed-point config; reply: status and the board's config hash */
    DP_LINK_LOAD = 0x03,   /* one chunk of the learned-state image (dp_cereb_save) to continue from */
    DP_LINK_SENSOR = 0x04, /* one period's measurement; reply: the command */
    DP_LINK_SAVE = 0x05,   /* one chunk of the board's learned-state image, read back at the end of a run */
    DP_LINK_RESUME = 0x06, /* after a watchdog hold: continue from the last stepped sequence number */
    DP_LINK_STATS = 0x07,  /* the board's timing of its control steps (dp_link_stats_t) */
    DP_LINK_REPLY = 0x80,
    DP_LINK_ERROR = 0xFF /* the board could not serve a request: a dp_link_err_t code */
} dp_link_type_t;

typedef enum {
    DP_LINK_ERR_TYPE = 1,     /* unknown request type */
    DP_LINK_ERR_LENGTH = 2,   /* payload of the wrong length */
    DP_LINK_ERR_STATE = 3,    /* request not valid in the board's state (e.g. SENSOR before CONFIG) */
    DP_LINK_ERR_SEQ = 4,      /* SENSOR sequence number neither the next nor the last one */
    DP_LINK_ERR_CONFIG = 5,   /* config refused by the core (detail: the dp_status_t) */
    DP_LINK_ERR_CAPACITY = 6, /* config larger than the board's memory */
    DP_LINK_ERR_IMAGE = 7     /* learned-state image refused (detail: the dp_status_t) */
} dp_link_err_t;

typedef struct {
    uint8_t version;
    uint8_t type;
    uint16_t seq;
    uint16_t len;
    uint8_t payload[DP_LINK_MAX_PAYLOAD];
} dp_link_frame_t;

/* Encodes a frame with its CRC and delimiter into out (DP_LINK_MAX_WIRE bytes suffice); the byte count, 0 if len is too
 * long. */
size_t dp_link_encode(uint8_t type, uint16_t seq, const uint8_t *payload, size_t len, uint8_t *out, size_t cap);

/* The receiver: bytes in, whole checked frames out. Errors are counted, the bytes up to the next 0x00 dropped. */
typedef struct {
    uint8_t buf[DP_COBS_MAX(DP_LINK_MAX_RAW)];
    uint16_t n;
    uint8_t overflow; /* 1: the frame being received is longer than any valid one: dropped at its delimiter */
    uint32_t frames, bad_crc, bad_cobs, bad_version, too_long;
} dp_link_rx_t;

void dp_link_rx_init(dp_link_rx_t *rx);
/* One received byte: 1 when it completed a valid frame (in *f), 0 otherwise (an invalid one counted). */
int dp_link_rx_byte(dp_link_rx_t *rx, uint8_t byte, dp_link_frame_t *f);

/* ---- Message payloads (little-endian), the same packing on both sides ---- */

/* HELLO's reply: who the board is and where it stands. */
typedef struct {
    uint32_t core_id;      /* hash of the core's sources the image was built from (mk/hil.mk) */
    uint8_t target;        /* dp_link_target_t */
    uint8_t flags;         /* DP_LINK_F_* */
    uint16_t last_seq;     /* the last SENSOR sequence number stepped */
    uint32_t config_hash;  /* CRC-32 of the config it runs (0: none) */
    uint16_t max_replicas; /* its capacities */
    uint16_t max_delay;
    uint16_t max_image;   /* bytes of learned-state image it can hold */
    uint16_t watchdog_ms; /* silence after which it holds */
    uint16_t stack_used;  /* stack high-water mark, bytes (painted stack) */
    uint16_t holds;       /* watchdog holds since reset */
} dp_link_hello_t;

#define DP_LINK_F_CONFIGURED 0x01u /* CONFIG accepted (and the image, if any, loaded) */
#define DP_LINK_F_RUNNING 0x02u    /* stepping SENSOR frames */
#define DP_LINK_F_HELD 0x04u       /* the watchdog fired: no movement until RESUME */

typedef enum { DP_LINK_T_HOST = 0, DP_LINK_T_M0 = 1, DP_LINK_T_M4 = 2, DP_LINK_T_RV32 = 3 } dp_link_target_t;

#define DP_LINK_HELLO_BYTES 24u
size_t dp_link_put_hello(const dp_link_hello_t *h, uint8_t *p);
dp_status_t dp_link_get_hello(const uint8_t *p, size_t len, dp_link_hello_t *h);

/* CONFIG: the cerebellum's and the reactive layer's fixed-point configs (its response and correction too) and the
 * condition. */
#define DP_LINK_CONFIG_MAX_BYTES (20u + 1u + 8u * DP_CEREB_MAX_REPLICAS + 14u + 51u + 3u)
size_t dp_link_put_config(const dp_cereb_config_t *cc, const dp_reactive_config_t *rc, uint8_t adaptive,
                          uint16_t image_bytes, uint8_t *p);
/* DP_E_FORMAT on a wrong length or n_replicas beyond DP_CEREB_MAX_REPLICAS; ranges are dp_ctrl_init's to check. */
dp_status_t dp_link_get_config(const uint8_t *p, size_t len, dp_cereb_config_t *cc, dp_reactive_config_t *rc,
                               uint8_t *adaptive, uint16_t *image_bytes);
/* The config hash both sides compare: CRC-32 of the CONFIG payload packed from the parsed structs. */
uint32_t dp_link_config_hash(const dp_cereb_config_t *cc, const dp_reactive_config_t *rc, uint8_t adaptive,
                             uint16_t image_bytes);

/* SENSOR: the controller's inputs (all of dp_ctrl_in_t but push.back_q24, which the step sets itself), and a new
 * home when the shape moved this period. */
typedef struct {
    dp_ctrl_in_t in;
    uint8_t set_home; /* 1: dp_reactive_set_home(home_q24) before the step */
    int32_t home_q24[2];
} dp_link_sensor_t;
#define DP_LINK_SENSOR_BYTES 35u
size_t dp_link_put_sensor(const dp_link_sensor_t *s, uint8_t *p);
dp_status_t dp_link_get_sensor(const uint8_t *p, size_t len, dp_link_sensor_t *s);

/* SENSOR's reply: the command, or a hold. */
typedef enum { DP_LINK_CMD_STEP = 0, DP_LINK_CMD_HOLD = 1 } dp_link_cmd_status_t;
typedef struct {
    uint8_t status; /* dp_link_cmd_status_t: HOLD carries no movement (the watchdog fired) */
    dp_ctrl_out_t out;
} dp_link_command_t;
#define DP_LINK_COMMAND_BYTES 34u
size_t dp_link_put_command(const dp_link_command_t *c, uint8_t *p);
dp_status_t dp_link_get_command(const uint8_t *p, size_t len, dp_link_command_t *c);

/* LOAD and SAVE chunks: offset, total, bytes (at most DP_LINK_CHUNK). */
#define DP_LINK_CHUNK 192u
size_t dp_link_put_chunk(uint16_t offset, uint16_t total, const uint8_t *data, size_t n, uint8_t *p);
dp_status_t dp_link_get_chunk(const uint8_t *p, size_t len, uint16_t *offset, uint16_t *total, const uint8_t **data,
                              size_t *n);

/*
 * STATS' reply: the board's own timing of its control steps, in its ticks, from the SENSOR frame's delimiter to the
 * reply's last byte written (decode, checks, step, encode, send; the per-byte receive before it is not included).
 */
typedef struct {
    uint32_t steps;        /* SENSOR frames stepped since reset */
    uint32_t ticks_sum;    /* their ticks, summed (saturating) */
    uint32_t ticks_max;    /* the longest one */
    uint32_t ticks_per_ms; /* the tick rate */
    uint16_t stack_used;   /* stack high-water mark, bytes */
    uint16_t ram_static;   /* .data + .bss, bytes */
} dp_link_stats_t;
#define DP_LINK_STATS_BYTES 20u
size_t dp_link_put_stats(const dp_link_stats_t *s, uint8_t *p);
dp_status_t dp_link_get_stats(const uint8_t *p, size_t len, dp_link_stats_t *s);

/* Little-endian helpers for the short payloads (RESUME, errors, acknowledgements). */
void dp_link_put_u16(uint8_t *p, uint16_t v);
void dp_link_put_u32(uint8_t *p, uint32_t v);
uint16_t dp_link_get_u16(const uint8_t *p);
uint32_t dp_link_get_u32(const uint8_t *p);

#ifdef __cplusplus
}
#endif

#endif
