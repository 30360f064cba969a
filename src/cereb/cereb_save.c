/* The cerebellum's learned state as a versioned, little-endian byte image (format in docs/model.md). */
#include "dacpaint/cereb.h"

#include <string.h>

#include "cereb_bases.h"
#include "image_bytes.h"
#include "dacpaint/assert.h"
#include "dacpaint/crc32.h"

#define SAVE_MAGIC0 'D'
#define SAVE_MAGIC1 'P'
#define SAVE_MAGIC2 'C'
#define SAVE_MAGIC3 'B'
#define SAVE_VERSION DP_CEREB_SAVE_VERSION /* 1: Q30 second stages, 2: U16 gains (refused, DP_E_VERSION) */

/* Bytes per part: config (thresholds, 2 coefficients per replica, eta, k_noi, w_max), bases, history, stats, CRC. */
static size_t config_bytes(unsigned n)
{
    return 4u * DP_CEREB_N_CS + 8u * n + 12u;
}

size_t dp_cereb_save_size(const dp_cereb_t *c)
{
    unsigned n = c->cfg.n_replicas, D = c->cfg.delay;
    return DP_CEREB_SAVE_HEADER_BYTES + config_bytes(n) + 20u * DP_CEREB_N_CS * n + 5u * D + 16u + 4u;
}

typedef struct {
    uint8_t *p;
} writer_t;

static void put_u8(writer_t *w, uint32_t v)
{
    *w->p++ = (uint8_t)v;
}
static void put_u16(writer_t *w, uint32_t v)
{
    w->p = dp_le_put_u16(w->p, v);
}
static void put_u32(writer_t *w, uint32_t v)
{
    w->p = dp_le_put_u32(w->p, v);
}
/* Two's complement bytes of a signed value: the conversion to uint32_t is defined for every int32_t. */
static void put_s32(writer_t *w, int32_t v)
{
    put_u32(w, (uint32_t)v);
}

typedef struct {
    const uint8_t *p;
} reader_t;

static uint32_t get_u8(reader_t *r)
{
    return *r->p++;
}
static uint32_t get_u16(reader_t *r)
{
    uint32_t v = dp_le_get_u16(r->p);
    r->p += 2;
    return v;
}
static uint32_t get_u32(reader_t *r)
{
    uint32_t v = dp_le_get_u32(r->p);
    r->p += 4;
    return v;
}
static int32_t get_s32(reader_t *r)
{
    int32_t v = dp_le_get_s32(r->p);
    r->p += 4;
    return v;
}

/* One basis; 0 when a value is outside its range (cereb.h: Q30 below 2^30, Q29 below 2^29, |w| <= w_max). */
DP_NOINLINE static int get_basis(reader_t *r, dp_cereb_basis_t *s, int32_t w_max)
{
    s->u = get_u32(r);
    s->p = get_u32(r);
    s->ud = get_u32(r);
    s->pd = get_u32(r);
    s->w = get_s32(r);
    return s->u < (1u << 30) && s->ud < (1u << 30) && s->p < (1u << 29) && s->pd < (1u << 29) && s->w <= w_max &&
           s->w >= -w_max;
}

static void put_config(writer_t *w, const dp_cereb_config_t *cfg)
{
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i)
        put_s32(w, cfg->threshold_q24[i]);
    for (unsigned j = 0; j < cfg->n_replicas; ++j) {
        put_s32(w, cfg->c_rise_q31[j]);
        put_s32(w, cfg->c_decay_q31[j]);
    }
    put_s32(w, cfg->eta_q31);
    put_s32(w, cfg->k_noi_q30);
    put_s32(w, cfg->w_max_q28);
}

size_t dp_cereb_save(const dp_cereb_t *c, uint8_t *buf, size_t cap)
{
    DP_ASSERT(c && buf);
    size_t size = dp_cereb_save_size(c);
    if (cap < size)
        return 0;
    const unsigned n = c->cfg.n_replicas, D = c->cfg.delay;
    writer_t w = {buf};
    put_u8(&w, SAVE_MAGIC0);
    put_u8(&w, SAVE_MAGIC1);
    put_u8(&w, SAVE_MAGIC2);
    put_u8(&w, SAVE_MAGIC3);
    put_u16(&w, SAVE_VERSION);
    put_u8(&w, n);
    put_u8(&w, 0); /* reserved */
    put_u16(&w, D);
    put_u16(&w, c->ring_pos);
    put_u32(&w, c->k);
    put_config(&w, &c->cfg);
    for (size_t b = 0; b < (size_t)DP_CEREB_N_CS * n; ++b) {
        const dp_cereb_basis_t *s = &c->mem.basis[b];
        put_u32(&w, s->u);
        put_u32(&w, s->p);
        put_u32(&w, s->ud);
        put_u32(&w, s->pd);
        put_s32(&w, s->w);
    }
    for (unsigned d = 0; d < D; ++d)
        put_u8(&w, c->mem.cs_ring[d]);
    for (unsigned d = 0; d < D; ++d)
        put_s32(&w, c->mem.cr_ring[d]);
    put_u32(&w, c->stats.w_sat);
    put_u32(&w, c->stats.cr_low);
    put_u32(&w, c->stats.cr_high);
    put_u32(&w, c->stats.us_clamp);
    put_u32(&w, dp_crc32(buf, size - 4u));
    return size;
}

unsigned dp_cereb_image_version(const uint8_t *buf, size_t len)
{
    if (len < 6u || buf[0] != SAVE_MAGIC0 || buf[1] != SAVE_MAGIC1 || buf[2] != SAVE_MAGIC2 || buf[3] != SAVE_MAGIC3)
        return 0;
    return (unsigned)buf[4] | (unsigned)buf[5] << 8;
}

dp_status_t dp_cereb_load(dp_cereb_t *c, const uint8_t *buf, size_t len)
{
    DP_ASSERT(c && buf);
    if (len < DP_CEREB_SAVE_HEADER_BYTES + 4u)
        return DP_E_FORMAT;
    if (buf[0] != SAVE_MAGIC0 || buf[1] != SAVE_MAGIC1 || buf[2] != SAVE_MAGIC2 || buf[3] != SAVE_MAGIC3)
        return DP_E_FORMAT;
    reader_t r = {buf + 4};
    if (get_u16(&r) != SAVE_VERSION)
        return DP_E_VERSION;
    unsigned n = get_u8(&r);
    (void)get_u8(&r);
    unsigned D = get_u16(&r);
    unsigned ring_pos = get_u16(&r);
    uint32_t k = get_u32(&r);
    if (n != c->cfg.n_replicas || D != c->cfg.delay)
        return DP_E_MISMATCH;
    if (len != dp_cereb_save_size(c))
        return DP_E_FORMAT;
    reader_t crc_r = {buf + len - 4u};
    if (get_u32(&crc_r) != dp_crc32(buf, len - 4u))
        return DP_E_FORMAT;
    if ((D > 0 && ring_pos >= D) || (D == 0 && ring_pos != 0))
        return DP_E_FORMAT;

    /* The config must be the one c was initialised with: compare its image byte for byte. */
    uint8_t expect[4u * DP_CEREB_N_CS + 8u * DP_CEREB_MAX_REPLICAS + 12u];
    writer_t w = {expect};
    put_config(&w, &c->cfg);
    size_t cb = config_bytes(n);
    if (memcmp(expect, r.p, cb) != 0)
        return DP_E_MISMATCH;
    r.p += cb;

    /* Check every basis before touching c, so that a bad image leaves it unchanged; then read them into c. */
    const uint8_t *bases = r.p;
    const size_t n_basis = (size_t)DP_CEREB_N_CS * n;
    for (size_t b = 0; b < n_basis; ++b) {
        dp_cereb_basis_t tmp;
        if (!get_basis(&r, &tmp, c->cfg.w_max_q28))
            return DP_E_FORMAT;
    }
    r.p = bases;
    for (size_t b = 0; b < n_basis; ++b)
        (void)get_basis(&r, &c->mem.basis[b], c->cfg.w_max_q28);
    for (unsigned d = 0; d < D; ++d)
        c->mem.cs_ring[d] = (uint8_t)get_u8(&r);
    for (unsigned d = 0; d < D; ++d)
        c->mem.cr_ring[d] = get_s32(&r);
    c->stats.w_sat = get_u32(&r);
    c->stats.cr_low = get_u32(&r);
    c->stats.cr_high = get_u32(&r);
    c->stats.us_clamp = get_u32(&r);
    c->k = k;
    c->ring_pos = (uint16_t)ring_pos;
    return DP_OK;
}
