/* COBS framing, frame checks and message packing of the plant-board link (layout in docs/embedded.md). */
#include "dacpaint/link.h"

#include <string.h>

#include "dacpaint/assert.h"

size_t dp_cobs_encode(const uint8_t *in, size_t n, uint8_t *out, size_t cap)
{
    DP_ASSERT(in || n == 0);
    DP_ASSERT(out);
    /* Capacity is checked byte by byte (no division: DP_COBS_MAX is for sizing buffers at compile time). */
    if (cap == 0)
        return 0;
    size_t code_at = 0, o = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < n; ++i) {
        if (o >= cap)
            return 0;
        if (in[i] == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = in[i];
            if (++code == 0xFF) {
                if (o >= cap)
                    return 0;
                out[code_at] = code;
                code_at = o++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    return o;
}

size_t dp_cobs_decode(const uint8_t *in, size_t n, uint8_t *out, size_t cap)
{
    DP_ASSERT(in && out);
    size_t i = 0, o = 0;
    while (i < n) {
        const uint8_t code = in[i++];
        if (code == 0 || (size_t)(code - 1u) > n - i)
            return 0;
        for (uint8_t k = 1; k < code; ++k) {
            if (in[i] == 0 || o >= cap)
                return 0;
            out[o++] = in[i++];
        }
        /* A group shorter than 255 stands for a zero, except at the very end of the frame. */
        if (code != 0xFF && i < n) {
            if (o >= cap)
                return 0;
            out[o++] = 0;
        }
    }
    return o;
}

void dp_link_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

void dp_link_put_u32(uint8_t *p, uint32_t v)
{
    dp_link_put_u16(p, (uint16_t)(v & 0xFFFFu));
    dp_link_put_u16(p + 2, (uint16_t)(v >> 16));
}

uint16_t dp_link_get_u16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}

uint32_t dp_link_get_u32(const uint8_t *p)
{
    return (uint32_t)dp_link_get_u16(p) | ((uint32_t)dp_link_get_u16(p + 2) << 16);
}

/* Two's complement both ways: uint32_t from int32_t is defined; back, values above INT32_MAX are mapped by hand. */
static void put_s32(uint8_t *p, int32_t v)
{
    dp_link_put_u32(p, (uint32_t)v);
}

static int32_t get_s32(const uint8_t *p)
{
    const uint32_t u = dp_link_get_u32(p);
    return u <= 0x7FFFFFFFu ? (int32_t)u : -(int32_t)(~u) - 1;
}

size_t dp_link_encode(uint8_t type, uint16_t seq, const uint8_t *payload, size_t len, uint8_t *out, size_t cap)
{
    DP_ASSERT(out && (payload || len == 0));
    if (len > DP_LINK_MAX_PAYLOAD)
        return 0;
    uint8_t raw[DP_LINK_MAX_RAW];
    raw[0] = DP_LINK_VERSION;
    raw[1] = type;
    dp_link_put_u16(raw + 2, seq);
    if (len)
        memcpy(raw + DP_LINK_HEADER_BYTES, payload, len);
    const size_t n = DP_LINK_HEADER_BYTES + len;
    dp_link_put_u32(raw + n, dp_crc32(raw, n));
    const size_t m = cap ? dp_cobs_encode(raw, n + 4u, out, cap - 1u) : 0;
    if (m == 0)
        return 0;
    out[m] = 0;
    return m + 1u;
}

void dp_link_rx_init(dp_link_rx_t *rx)
{
    DP_ASSERT(rx);
    memset(rx, 0, sizeof *rx);
}

/* A whole encoded frame (delimiter stripped) to f: 1 when it decodes, checks and has this build's version. */
static int rx_frame(dp_link_rx_t *rx, dp_link_frame_t *f)
{
    uint8_t raw[DP_LINK_MAX_RAW];
    const size_t n = dp_cobs_decode(rx->buf, rx->n, raw, sizeof raw);
    if (n < DP_LINK_HEADER_BYTES + 4u) {
        ++rx->bad_cobs;
        return 0;
    }
    if (dp_crc32(raw, n - 4u) != dp_link_get_u32(raw + n - 4u)) {
        ++rx->bad_crc;
        return 0;
    }
    if (raw[0] != DP_LINK_VERSION) {
        ++rx->bad_version;
        return 0;
    }
    f->version = raw[0];
    f->type = raw[1];
    f->seq = dp_link_get_u16(raw + 2);
    f->len = (uint16_t)(n - 4u - DP_LINK_HEADER_BYTES);
    memcpy(f->payload, raw + DP_LINK_HEADER_BYTES, f->len);
    ++rx->frames;
    return 1;
}

int dp_link_rx_byte(dp_link_rx_t *rx, uint8_t byte, dp_link_frame_t *f)
{
    DP_ASSERT(rx && f);
    if (byte != 0) {
        if (rx->n < sizeof rx->buf)
            rx->buf[rx->n++] = byte;
        else
            rx->overflow = 1;
        return 0;
    }
    int got = 0;
    if (rx->overflow)
        ++rx->too_long;
    else if (rx->n > 0) /* back-to-back delimiters are idle line, not frames */
        got = rx_frame(rx, f);
    rx->n = 0;
    rx->overflow = 0;
    return got;
}

size_t dp_link_put_hello(const dp_link_hello_t *h, uint8_t *p)
{
    dp_link_put_u32(p, h->core_id);
    p[4] = h->target;
    p[5] = h->flags;
    dp_link_put_u16(p + 6, h->last_seq);
    dp_link_put_u32(p + 8, h->config_hash);
    dp_link_put_u16(p + 12, h->max_replicas);
    dp_link_put_u16(p + 14, h->max_delay);
    dp_link_put_u16(p + 16, h->max_image);
    dp_link_put_u16(p + 18, h->watchdog_ms);
    dp_link_put_u16(p + 20, h->stack_used);
    dp_link_put_u16(p + 22, h->holds);
    return DP_LINK_HELLO_BYTES;
}

dp_status_t dp_link_get_hello(const uint8_t *p, size_t len, dp_link_hello_t *h)
{
    if (len != DP_LINK_HELLO_BYTES)
        return DP_E_FORMAT;
    h->core_id = dp_link_get_u32(p);
    h->target = p[4];
    h->flags = p[5];
    h->last_seq = dp_link_get_u16(p + 6);
    h->config_hash = dp_link_get_u32(p + 8);
    h->max_replicas = dp_link_get_u16(p + 12);
    h->max_delay = dp_link_get_u16(p + 14);
    h->max_image = dp_link_get_u16(p + 16);
    h->watchdog_ms = dp_link_get_u16(p + 18);
    h->stack_used = dp_link_get_u16(p + 20);
    h->holds = dp_link_get_u16(p + 22);
    return DP_OK;
}

static size_t config_bytes(unsigned n)
{
    return 20u + 1u + 8u * n + 14u + 51u + 3u;
}

size_t dp_link_put_config(const dp_cereb_config_t *cc, const dp_reactive_config_t *rc, uint8_t adaptive,
                          uint16_t image_bytes, uint8_t *p)
{
    DP_ASSERT(cc && rc && p && cc->n_replicas <= DP_CEREB_MAX_REPLICAS);
    uint8_t *q = p;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i, q += 4)
        put_s32(q, cc->threshold_q24[i]);
    *q++ = cc->n_replicas;
    for (unsigned j = 0; j < cc->n_replicas; ++j, q += 8) {
        put_s32(q, cc->c_rise_q31[j]);
        put_s32(q + 4, cc->c_decay_q31[j]);
    }
    dp_link_put_u16(q, cc->delay);
    put_s32(q + 2, cc->eta_q31);
    put_s32(q + 6, cc->k_noi_q30);
    put_s32(q + 10, cc->w_max_q28);
    q += 14;
    put_s32(q, rc->epsilon_q30);
    put_s32(q + 4, rc->rehome_q30);
    for (unsigned a = 0; a < 2; ++a) {
        put_s32(q + 8 + 4 * a, rc->home_q24[a]);
        put_s32(q + 16 + 4 * a, rc->area_min_q24[a]);
        put_s32(q + 24 + 4 * a, rc->area_max_q24[a]);
    }
    put_s32(q + 32, rc->explore_mean_q24);
    put_s32(q + 36, rc->explore_std_q24);
    dp_link_put_u16(q + 40, rc->move_iterations);
    dp_link_put_u32(q + 42, rc->seed);
    q[46] = rc->response;
    put_s32(q + 47, rc->correct_q24);
    q += 51;
    *q++ = adaptive;
    dp_link_put_u16(q, image_bytes);
    q += 2;
    return (size_t)(q - p);
}

dp_status_t dp_link_get_config(const uint8_t *p, size_t len, dp_cereb_config_t *cc, dp_reactive_config_t *rc,
                               uint8_t *adaptive, uint16_t *image_bytes)
{
    DP_ASSERT(p && cc && rc && adaptive && image_bytes);
    if (len < config_bytes(0))
        return DP_E_FORMAT;
    const uint8_t n = p[20];
    if (n > DP_CEREB_MAX_REPLICAS || len != config_bytes(n))
        return DP_E_FORMAT;
    memset(cc, 0, sizeof *cc);
    memset(rc, 0, sizeof *rc);
    const uint8_t *q = p;
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i, q += 4)
        cc->threshold_q24[i] = get_s32(q);
    cc->n_replicas = *q++;
    for (unsigned j = 0; j < n; ++j, q += 8) {
        cc->c_rise_q31[j] = get_s32(q);
        cc->c_decay_q31[j] = get_s32(q + 4);
    }
    cc->delay = dp_link_get_u16(q);
    cc->eta_q31 = get_s32(q + 2);
    cc->k_noi_q30 = get_s32(q + 6);
    cc->w_max_q28 = get_s32(q + 10);
    q += 14;
    rc->epsilon_q30 = get_s32(q);
    rc->rehome_q30 = get_s32(q + 4);
    for (unsigned a = 0; a < 2; ++a) {
        rc->home_q24[a] = get_s32(q + 8 + 4 * a);
        rc->area_min_q24[a] = get_s32(q + 16 + 4 * a);
        rc->area_max_q24[a] = get_s32(q + 24 + 4 * a);
    }
    rc->explore_mean_q24 = get_s32(q + 32);
    rc->explore_std_q24 = get_s32(q + 36);
    rc->move_iterations = dp_link_get_u16(q + 40);
    rc->seed = dp_link_get_u32(q + 42);
    rc->response = q[46];
    rc->correct_q24 = get_s32(q + 47);
    q += 51;
    *adaptive = *q++;
    *image_bytes = dp_link_get_u16(q);
    return DP_OK;
}

uint32_t dp_link_config_hash(const dp_cereb_config_t *cc, const dp_reactive_config_t *rc, uint8_t adaptive,
                             uint16_t image_bytes)
{
    uint8_t buf[DP_LINK_CONFIG_MAX_BYTES];
    return dp_crc32(buf, dp_link_put_config(cc, rc, adaptive, image_bytes, buf));
}

size_t dp_link_put_sensor(const dp_link_sensor_t *s, uint8_t *p)
{
    put_s32(p, s->in.x_q24[0]);
    put_s32(p + 4, s->in.x_q24[1]);
    put_s32(p + 8, s->in.d_q24);
    put_s32(p + 12, s->in.us_q30);
    p[16] = s->set_home;
    put_s32(p + 17, s->home_q24[0]);
    put_s32(p + 21, s->home_q24[1]);
    dp_link_put_u32(p + 25, s->in.push.turn);
    p[29] = s->in.push.valid;
    dp_link_put_u32(p + 30, s->in.outward_turn);
    p[34] = s->in.inside;
    return DP_LINK_SENSOR_BYTES;
}

dp_status_t dp_link_get_sensor(const uint8_t *p, size_t len, dp_link_sensor_t *s)
{
    if (len != DP_LINK_SENSOR_BYTES || p[16] > 1 || p[29] > 1 || p[34] > 1)
        return DP_E_FORMAT;
    s->in.x_q24[0] = get_s32(p);
    s->in.x_q24[1] = get_s32(p + 4);
    s->in.d_q24 = get_s32(p + 8);
    s->in.us_q30 = get_s32(p + 12);
    s->in.push.turn = dp_link_get_u32(p + 25);
    s->in.push.valid = p[29];
    s->in.push.back_q24 = 0; /* the step sets it from d and inside */
    s->in.outward_turn = dp_link_get_u32(p + 30);
    s->in.inside = p[34];
    s->set_home = p[16];
    s->home_q24[0] = get_s32(p + 17);
    s->home_q24[1] = get_s32(p + 21);
    return DP_OK;
}

size_t dp_link_put_command(const dp_link_command_t *c, uint8_t *p)
{
    p[0] = c->status;
    put_s32(p + 1, c->out.target_q24[0]);
    put_s32(p + 5, c->out.target_q24[1]);
    put_s32(p + 9, c->out.h_q30);
    put_s32(p + 13, c->out.cr_q30);
    put_s32(p + 17, c->out.e_q30);
    p[21] = c->out.cs;
    p[22] = c->out.new_target;
    p[23] = c->out.mode;
    p[24] = c->out.cause;
    dp_link_put_u32(p + 25, c->out.dir.turn);
    p[29] = c->out.dir.valid;
    put_s32(p + 30, c->out.dir.back_q24);
    return DP_LINK_COMMAND_BYTES;
}

dp_status_t dp_link_get_command(const uint8_t *p, size_t len, dp_link_command_t *c)
{
    if (len != DP_LINK_COMMAND_BYTES || p[0] > DP_LINK_CMD_HOLD || p[22] > 2 || p[23] > DP_RX_CORRECT ||
        p[24] > DP_RX_CAUSE_ANTICIP || p[21] >= (1u << DP_CEREB_N_CS) || p[29] > 1)
        return DP_E_FORMAT;
    c->status = p[0];
    c->out.target_q24[0] = get_s32(p + 1);
    c->out.target_q24[1] = get_s32(p + 5);
    c->out.h_q30 = get_s32(p + 9);
    c->out.cr_q30 = get_s32(p + 13);
    c->out.e_q30 = get_s32(p + 17);
    c->out.cs = p[21];
    c->out.new_target = p[22];
    c->out.mode = p[23];
    c->out.cause = p[24];
    c->out.dir.turn = dp_link_get_u32(p + 25);
    c->out.dir.valid = p[29];
    c->out.dir.back_q24 = get_s32(p + 30);
    return DP_OK;
}

size_t dp_link_put_chunk(uint16_t offset, uint16_t total, const uint8_t *data, size_t n, uint8_t *p)
{
    DP_ASSERT(n <= DP_LINK_CHUNK && (data || n == 0));
    dp_link_put_u16(p, offset);
    dp_link_put_u16(p + 2, total);
    if (n)
        memcpy(p + 4, data, n);
    return 4u + n;
}

dp_status_t dp_link_get_chunk(const uint8_t *p, size_t len, uint16_t *offset, uint16_t *total, const uint8_t **data,
                              size_t *n)
{
    if (len < 4u || len > 4u + DP_LINK_CHUNK)
        return DP_E_FORMAT;
    *offset = dp_link_get_u16(p);
    *total = dp_link_get_u16(p + 2);
    *n = len - 4u;
    *data = p + 4;
    if ((size_t)*offset + *n > *total)
        return DP_E_FORMAT;
    return DP_OK;
}

size_t dp_link_put_stats(const dp_link_stats_t *s, uint8_t *p)
{
    dp_link_put_u32(p, s->steps);
    dp_link_put_u32(p + 4, s->ticks_sum);
    dp_link_put_u32(p + 8, s->ticks_max);
    dp_link_put_u32(p + 12, s->ticks_per_ms);
    dp_link_put_u16(p + 16, s->stack_used);
    dp_link_put_u16(p + 18, s->ram_static);
    return DP_LINK_STATS_BYTES;
}

dp_status_t dp_link_get_stats(const uint8_t *p, size_t len, dp_link_stats_t *s)
{
    if (len != DP_LINK_STATS_BYTES)
        return DP_E_FORMAT;
    s->steps = dp_link_get_u32(p);
    s->ticks_sum = dp_link_get_u32(p + 4);
    s->ticks_max = dp_link_get_u32(p + 8);
    s->ticks_per_ms = dp_link_get_u32(p + 12);
    s->stack_used = dp_link_get_u16(p + 16);
    s->ram_static = dp_link_get_u16(p + 18);
    return DP_OK;
}
