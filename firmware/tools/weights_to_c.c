/*
 * Host tool: turns a dp_cereb_save file (paint_sim --save-weights), or a bundle of a cerebellum and its contextual
 * layer (dp_context_bundle_save: paint_sim --save-weights with the layer), into a C source with a const array.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/cereb.h"
#include "dacpaint/context.h"

/* Little-endian fields of the version-2 image (docs/model.md, "Saved state"). */
static uint32_t le16(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}
static uint32_t le32(const uint8_t *p)
{
    return le16(p) | le16(p + 2) << 16;
}
static int32_t le_s32(const uint8_t *p)
{
    uint32_t u = le32(p);
    return u <= (uint32_t)INT32_MAX ? (int32_t)u : (int32_t)(u - 0x80000000u) + INT32_MIN;
}

/*
 * The image carries its own fixed-point config: rebuild it, initialise a
 * cerebellum with it and let dp_cereb_load check the image (magic, version,
 * size, CRC, ranges) exactly as the firmware will.
 */
static const char *check_image(const uint8_t *b, size_t len, dp_cereb_config_t *cfg)
{
    static char version_why[256];
    static dp_cereb_storage_t storage;
    static dp_cereb_t c;
    if (len < DP_CEREB_SAVE_HEADER_BYTES || memcmp(b, "DPCB", 4) != 0)
        return "not a dp_cereb_save image (no DPCB magic)";
    memset(cfg, 0, sizeof *cfg);
    cfg->n_replicas = b[6];
    cfg->delay = (uint16_t)le16(b + 8);
    size_t off = DP_CEREB_SAVE_HEADER_BYTES;
    size_t cfg_end = off + 4u * DP_CEREB_N_CS + 8u * cfg->n_replicas + 12u;
    if (cfg->n_replicas < 1 || cfg->n_replicas > DP_CEREB_MAX_REPLICAS || len < cfg_end)
        return "replica count out of range or image truncated";
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i, off += 4)
        cfg->threshold_q24[i] = le_s32(b + off);
    for (unsigned j = 0; j < cfg->n_replicas; ++j, off += 8) {
        cfg->c_rise_q31[j] = le_s32(b + off);
        cfg->c_decay_q31[j] = le_s32(b + off + 4);
    }
    cfg->eta_q31 = le_s32(b + off);
    cfg->k_noi_q30 = le_s32(b + off + 4);
    cfg->w_max_q28 = le_s32(b + off + 8);
    if (dp_cereb_init(&c, cfg, dp_cereb_storage_mem(&storage)) != DP_OK)
        return "the image's config is out of range";
    switch (dp_cereb_load(&c, b, len)) {
    case DP_OK:
        return NULL;
    case DP_E_VERSION:
        snprintf(version_why, sizeof version_why,
                 "image version %u; this build reads version %u only (version 1 images predate the Q29 filter "
                 "states and cannot be continued bit for bit: save the cerebellum again with this build)",
                 dp_cereb_image_version(b, len), DP_CEREB_SAVE_VERSION);
        return version_why;
    default:
        return "corrupt image (size, CRC or a state value out of range)";
    }
}

/* The layer's image of a bundle, checked by dp_context_check against a layer for the cerebellum of cfg. */
static const char *check_context(const uint8_t *b, size_t len, const dp_cereb_config_t *cfg, dp_context_config_t *xc)
{
    static dp_cereb_storage_t storage;
    static dp_cereb_t c;
    static dp_context_storage_t ltm;
    static dp_context_t x;
    if (len < DP_CONTEXT_SAVE_HEADER_BYTES + 4u || memcmp(b, "DPCX", 4) != 0)
        return "the bundle's second image is not a dp_context_save image (no DPCX magic)";
    xc->absence_iterations = le32(b + DP_CONTEXT_SAVE_HEADER_BYTES);
    if (dp_cereb_init(&c, cfg, dp_cereb_storage_mem(&storage)) != DP_OK ||
        dp_context_init(&x, xc, dp_context_storage_mem(&ltm), &c) != DP_OK)
        return "the layer's config is out of range";
    switch (dp_context_check(&x, b, len)) {
    case DP_OK:
        return NULL;
    case DP_E_VERSION:
        return "unsupported layer image version";
    case DP_E_MISMATCH:
        return "the layer's image was made for another cerebellum";
    default:
        return "corrupt layer image (size, CRC or a state value out of range)";
    }
}

static int valid_name(const char *s)
{
    if (!(*s == '_' || (*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z')))
        return 0;
    for (; *s; ++s)
        if (!(*s == '_' || (*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9')))
            return 0;
    return 1;
}

static void write_list(FILE *out, const char *field, const long *v, unsigned n)
{
    fprintf(out, "    .%s = {", field);
    for (unsigned i = 0; i < n; ++i)
        fprintf(out, "%s%ld", i ? ", " : "", v[i]);
    fprintf(out, "},\n");
}

/* The config the image holds, so that the firmware initialises the cerebellum the load expects. */
static void write_config(FILE *out, const char *name, const dp_cereb_config_t *cfg)
{
    long v[DP_CEREB_MAX_REPLICAS];
    fprintf(out, "const dp_cereb_config_t %s_config = {\n", name);
    for (unsigned i = 0; i < DP_CEREB_N_CS; ++i)
        v[i] = cfg->threshold_q24[i];
    write_list(out, "threshold_q24", v, DP_CEREB_N_CS);
    fprintf(out, "    .n_replicas = %u,\n", (unsigned)cfg->n_replicas);
    for (unsigned j = 0; j < cfg->n_replicas; ++j)
        v[j] = cfg->c_rise_q31[j];
    write_list(out, "c_rise_q31", v, cfg->n_replicas);
    for (unsigned j = 0; j < cfg->n_replicas; ++j)
        v[j] = cfg->c_decay_q31[j];
    write_list(out, "c_decay_q31", v, cfg->n_replicas);
    fprintf(out, "    .delay = %u,\n    .eta_q31 = %ld,\n    .k_noi_q30 = %ld,\n    .w_max_q28 = %ld,\n};\n\n",
            (unsigned)cfg->delay, (long)cfg->eta_q31, (long)cfg->k_noi_q30, (long)cfg->w_max_q28);
}

int main(int argc, char **argv)
{
    if (argc != 4 || !valid_name(argv[2])) {
        fprintf(stderr, "usage: weights_to_c SAVED_FILE C_NAME OUTPUT.c\n"
                        "  writes const uint8_t C_NAME[] (the image) and const size_t C_NAME_size, for dp_cereb_load,\n"
                        "  and const dp_cereb_config_t C_NAME_config, the config it was saved with (dp_cereb_init);\n"
                        "  for a bundle (cerebellum + contextual layer, for dp_context_bundle_load) also\n"
                        "  const dp_context_config_t C_NAME_context_config (dp_context_init)\n");
        return 2;
    }
    FILE *in = fopen(argv[1], "rb");
    if (!in) {
        fprintf(stderr, "weights_to_c: %s: %s\n", argv[1], strerror(errno));
        return 1;
    }
    /* The largest image: every capacity at its maximum. */
    static uint8_t buf[DP_CONTEXT_BUNDLE_HEADER_BYTES + DP_CEREB_SAVE_HEADER_BYTES + 4u * DP_CEREB_N_CS +
                       4u * DP_CEREB_MAX_REPLICAS + 12u + 20u * DP_CEREB_MAX_BASES + 5u * DP_CEREB_MAX_DELAY + 16u +
                       4u + DP_CONTEXT_SAVE_HEADER_BYTES + 40u + 8u * DP_CEREB_MAX_BASES + 1u];
    size_t len = fread(buf, 1, sizeof buf, in);
    int read_error = ferror(in);
    fclose(in);
    if (read_error || len == sizeof buf) {
        fprintf(stderr, "weights_to_c: %s: %s\n", argv[1], read_error ? "read error" : "larger than any saved state");
        return 1;
    }
    dp_cereb_config_t cfg;
    dp_context_config_t xc;
    dp_context_bundle_t parts = {buf, NULL, len, 0}; /* a cerebellum's image alone: the whole file */
    const int bundle = len >= 4 && memcmp(buf, "DPRS", 4) == 0;
    const char *why = NULL;
    if (bundle && dp_context_bundle_split(buf, len, &parts) != DP_OK)
        why = "not a bundle (bad version or lengths)";
    if (!why)
        why = check_image(parts.cereb, parts.cereb_len, &cfg);
    if (!why && bundle)
        why = check_context(parts.context, parts.context_len, &cfg, &xc);
    if (why) {
        fprintf(stderr, "weights_to_c: %s: %s\n", argv[1], why);
        return 1;
    }
    FILE *out = fopen(argv[3], "w");
    if (!out) {
        fprintf(stderr, "weights_to_c: %s: %s\n", argv[3], strerror(errno));
        return 1;
    }
    fprintf(out, "/* Generated by weights_to_c: %s (n = %u, D = %u, k = %lu), for %s. */\n",
            bundle ? "a bundle of a cerebellum and its contextual layer" : "a dp_cereb_save image",
            (unsigned)cfg.n_replicas, (unsigned)cfg.delay, (unsigned long)le32(parts.cereb + 12),
            bundle ? "dp_context_bundle_load" : "dp_cereb_load");
    fprintf(out, "#include <stddef.h>\n#include <stdint.h>\n\n#include \"dacpaint/%s.h\"\n\n", bundle ? "context" : "cereb");
    fprintf(
        out,
        "extern const uint8_t %s[%zu];\nextern const size_t %s_size;\nextern const dp_cereb_config_t %s_config;\n\n",
        argv[2], len, argv[2], argv[2]);
    if (bundle)
        fprintf(out, "extern const dp_context_config_t %s_context_config;\n\n", argv[2]);
    write_config(out, argv[2], &cfg);
    if (bundle)
        fprintf(out, "const dp_context_config_t %s_context_config = {.absence_iterations = %lu};\n\n", argv[2],
                (unsigned long)xc.absence_iterations);
    fprintf(out, "const uint8_t %s[%zu] = {", argv[2], len);
    for (size_t i = 0; i < len; ++i)
        fprintf(out, "%s0x%02x,", i % 12 == 0 ? "\n    " : " ", buf[i]);
    fprintf(out, "\n};\nconst size_t %s_size = %zu;\n", argv[2], len);
    if (fclose(out) != 0) {
        fprintf(stderr, "weights_to_c: %s: write error\n", argv[3]);
        remove(argv[3]);
        return 1;
    }
    return 0;
}
