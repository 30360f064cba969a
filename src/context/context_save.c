/* The contextual layer's state as a versioned, little-endian byte image (format in docs/model.md). */
#include "dacpaint/context.h"

#include <string.h>

#include "../cereb/image_bytes.h"
#include "dacpaint/assert.h"
#include "dacpaint/crc32.h"

#define SAVE_VERSION 1u
/* After the header: config (absence_iterations, n_basis, w_max), state (quiet, 4 flags), stats (4), LTM, onset, CRC. */
#define FIXED_BYTES (DP_CONTEXT_SAVE_HEADER_BYTES + 12u + 8u + 16u + 4u)

size_t dp_context_save_size(const dp_context_t *x)
{
    DP_ASSERT(x != NULL);
    return FIXED_BYTES + 8u * (size_t)x->n_basis;
}

size_t dp_context_save(const dp_context_t *x, uint8_t *buf, size_t cap)
{
    DP_ASSERT(x != NULL && buf != NULL);
    const size_t n = dp_context_save_size(x);
    if (cap < n)
        return 0;
    uint8_t *p = buf;
    memcpy(p, "DPCX", 4);
    p += 4;
    p = dp_le_put_u32(p, SAVE_VERSION);
    p = dp_le_put_u32(p, (uint32_t)n);
    p = dp_le_put_u32(p, x->cfg.absence_iterations);
    p = dp_le_put_u32(p, x->n_basis);
    p = dp_le_put_u32(p, (uint32_t)x->w_max_q28);
    p = dp_le_put_u32(p, x->quiet);
    *p++ = x->has_memory;
    *p++ = x->absent;
    *p++ = x->us_prev;
    *p++ = x->learning_own;
    p = dp_le_put_u32(p, x->stats.consolidations);
    p = dp_le_put_u32(p, x->stats.retrievals);
    p = dp_le_put_u32(p, x->stats.yields);
    p = dp_le_put_u32(p, x->stats.gated);
    for (uint32_t b = 0; b < x->n_basis; ++b)
        p = dp_le_put_u32(p, (uint32_t)x->mem.w[b]);
    for (uint32_t b = 0; b < x->n_basis; ++b)
        p = dp_le_put_u32(p, (uint32_t)x->mem.onset[b]);
    p = dp_le_put_u32(p, dp_crc32(buf, (size_t)(p - buf)));
    DP_ASSERT((size_t)(p - buf) == n);
    return n;
}

dp_status_t dp_context_check(const dp_context_t *x, const uint8_t *buf, size_t len)
{
    DP_ASSERT(x != NULL && buf != NULL);
    if (len < DP_CONTEXT_SAVE_HEADER_BYTES || memcmp(buf, "DPCX", 4) != 0)
        return DP_E_FORMAT;
    if (dp_le_get_u32(buf + 4) != SAVE_VERSION)
        return DP_E_VERSION;
    const size_t n = dp_context_save_size(x);
    if (dp_le_get_u32(buf + 8) != len || len < FIXED_BYTES)
        return DP_E_FORMAT;
    if (dp_crc32(buf, len - 4u) != dp_le_get_u32(buf + len - 4u))
        return DP_E_FORMAT;
    const uint8_t *p = buf + DP_CONTEXT_SAVE_HEADER_BYTES;
    if (dp_le_get_u32(p) != x->cfg.absence_iterations || dp_le_get_u32(p + 4) != x->n_basis || dp_le_get_s32(p + 8) != x->w_max_q28 ||
        len != n)
        return DP_E_MISMATCH;
    p += 12;
    const uint8_t *f = p + 4;
    for (unsigned i = 0; i < 4; ++i)
        if (f[i] > 1)
            return DP_E_FORMAT;
    if (f[1] && !f[0]) /* an absence retrieves a memory: there must be one */
        return DP_E_FORMAT;
    /* The LTM goes back into the cerebellum on a retrieval: both arrays must hold weights the cerebellum can hold. */
    for (uint32_t b = 0; b < 2u * x->n_basis; ++b) {
        const int32_t w = dp_le_get_s32(p + 24 + 4u * b);
        if (w > x->w_max_q28 || w < -x->w_max_q28)
            return DP_E_FORMAT;
    }
    return DP_OK;
}

dp_status_t dp_context_load(dp_context_t *x, const uint8_t *buf, size_t len)
{
    const dp_status_t st = dp_context_check(x, buf, len);
    if (st != DP_OK)
        return st;
    const uint8_t *p = buf + DP_CONTEXT_SAVE_HEADER_BYTES + 12u;
    const uint8_t *f = p + 4;
    x->quiet = dp_le_get_u32(p);
    x->has_memory = f[0];
    x->absent = f[1];
    x->us_prev = f[2];
    x->learning_own = f[3];
    x->recall = 0; /* acted on within the step that set it: never pending between steps */
    p += 8;
    x->stats.consolidations = dp_le_get_u32(p);
    x->stats.retrievals = dp_le_get_u32(p + 4);
    x->stats.yields = dp_le_get_u32(p + 8);
    x->stats.gated = dp_le_get_u32(p + 12);
    p += 16;
    for (uint32_t b = 0; b < x->n_basis; ++b, p += 4)
        x->mem.w[b] = dp_le_get_s32(p);
    for (uint32_t b = 0; b < x->n_basis; ++b, p += 4)
        x->mem.onset[b] = dp_le_get_s32(p);
    return DP_OK;
}

/* The bundle: "DPRS", version, the two images' lengths, then the cerebellum's image and the layer's. */
#define BUNDLE_VERSION 1u

size_t dp_context_bundle_size(const dp_cereb_t *c, const dp_context_t *x)
{
    return DP_CONTEXT_BUNDLE_HEADER_BYTES + dp_cereb_save_size(c) + dp_context_save_size(x);
}

size_t dp_context_bundle_save(const dp_cereb_t *c, const dp_context_t *x, uint8_t *buf, size_t cap)
{
    DP_ASSERT(c != NULL && x != NULL && buf != NULL);
    const size_t nc = dp_cereb_save_size(c), nx = dp_context_save_size(x);
    if (cap < DP_CONTEXT_BUNDLE_HEADER_BYTES + nc + nx)
        return 0;
    memcpy(buf, "DPRS", 4);
    (void)dp_le_put_u32(dp_le_put_u32(dp_le_put_u32(buf + 4, BUNDLE_VERSION), (uint32_t)nc), (uint32_t)nx);
    uint8_t *p = buf + DP_CONTEXT_BUNDLE_HEADER_BYTES;
    if (dp_cereb_save(c, p, nc) != nc || dp_context_save(x, p + nc, nx) != nx)
        return 0;
    return DP_CONTEXT_BUNDLE_HEADER_BYTES + nc + nx;
}

dp_status_t dp_context_bundle_split(const uint8_t *buf, size_t len, dp_context_bundle_t *parts)
{
    DP_ASSERT(buf != NULL && parts != NULL);
    if (len < DP_CONTEXT_BUNDLE_HEADER_BYTES || memcmp(buf, "DPRS", 4) != 0)
        return DP_E_FORMAT;
    if (dp_le_get_u32(buf + 4) != BUNDLE_VERSION)
        return DP_E_VERSION;
    const size_t nc = dp_le_get_u32(buf + 8), nx = dp_le_get_u32(buf + 12), body = len - DP_CONTEXT_BUNDLE_HEADER_BYTES;
    if (nc > body || nx != body - nc)
        return DP_E_FORMAT;
    parts->cereb = buf + DP_CONTEXT_BUNDLE_HEADER_BYTES;
    parts->cereb_len = nc;
    parts->context = parts->cereb + nc;
    parts->context_len = nx;
    return DP_OK;
}

dp_status_t dp_context_bundle_load(dp_cereb_t *c, dp_context_t *x, const uint8_t *buf, size_t len)
{
    DP_ASSERT(c != NULL && x != NULL);
    dp_context_bundle_t parts;
    dp_status_t st = dp_context_bundle_split(buf, len, &parts);
    if (st == DP_OK)
        st = dp_context_check(x, parts.context, parts.context_len);
    if (st == DP_OK)
        st = dp_cereb_load(c, parts.cereb, parts.cereb_len); /* c unchanged on failure */
    if (st == DP_OK)
        st = dp_context_load(x, parts.context, parts.context_len); /* checked above: cannot fail */
    return st;
}
