/* CUnit suite of the core on microcontrollers: golden vectors on the host and under QEMU, deployment, checks. */
#include <CUnit/CUnit.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "support/cu_run.h"
#include "support/golden.h"
#include "support/golden_context.h"
#include "support/golden_skin.h"
#include "support/golden_vision.h"
#include "support/tmpdir.h"

/* What mk/cross.mk builds: every target at both levels, each a golden and a deployment image. */
static const char *const targets[] = {"m0plus", "m3", "m4", "m7", "rv32"};
static const char *const opts[] = {"Os", "O2"};
#define N_TARGETS (sizeof targets / sizeof targets[0])
#define N_OPTS (sizeof opts / sizeof opts[0])
#define XC "build/cross"

static uint32_t fnv1a_bytes(const uint8_t *p, size_t n)
{
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < n; ++i)
        h = (h ^ p[i]) * 16777619u;
    return h;
}

/* Runs a shell command, collecting stdout and stderr into out; returns the exit status (-1 if it did not exit). */
static int run_capture(const char *cmd, char *out, size_t cap)
{
    char full[1024];
    snprintf(full, sizeof full, "%s 2>&1", cmd);
    FILE *p = popen(full, "r");
    if (!p)
        return -1;
    size_t n = fread(out, 1, cap - 1, p);
    out[n] = '\0';
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The value after "<key> 0x" or "<key> " on its own line of the firmware's output; 0 and *found = 0 if absent. */
static uint32_t field(const char *text, const char *key, int *found)
{
    char pat[64];
    snprintf(pat, sizeof pat, "%s ", key);
    for (const char *s = text; (s = strstr(s, pat)) != NULL; s += strlen(pat)) {
        if (s != text && s[-1] != '\n')
            continue;
        *found = 1;
        return (uint32_t)strtoul(s + strlen(pat), NULL, 0);
    }
    *found = 0;
    return 0;
}

static size_t read_file(const char *path, uint8_t *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    size_t n = fread(buf, 1, cap, f);
    fclose(f);
    return n;
}

/* The host's golden values: the firmware images must print these, and they the committed ones. */
static void test_host_hashes(void)
{
    uint32_t h = dp_golden_cereb_hash(DP_GOLDEN_ITERATIONS);
    CU_ASSERT_EQUAL(h, DP_GOLDEN_CEREB_HASH);
    h = dp_golden_edge_hash();
    printf("\n    edge stream 0x%08x", (unsigned)h);
    CU_ASSERT_EQUAL(h, DP_GOLDEN_EDGE_HASH);
    h = dp_golden_ctrl_hash(DP_GOLDEN_CTRL_ITERATIONS);
    printf(", controller stream 0x%08x", (unsigned)h);
    CU_ASSERT_EQUAL(h, DP_GOLDEN_CTRL_HASH);

    static uint8_t saved[DP_GOLDEN_SAVE_BYTES];
    CU_ASSERT_FATAL(dp_golden_ctrl_save(DP_GOLDEN_SAVE_ITERATIONS, saved, sizeof saved) == sizeof saved);
    uint32_t hl = 0;
    CU_ASSERT_EQUAL(dp_golden_ctrl_hash_loaded(saved, sizeof saved, DP_GOLDEN_CTRL_ITERATIONS, &hl), DP_OK);
    printf(", continued from the save 0x%08x", (unsigned)hl);
    CU_ASSERT_EQUAL(hl, DP_GOLDEN_LOAD_HASH);
    /* The continuation is not a fresh run: the loaded weights change the stream. */
    CU_ASSERT_NOT_EQUAL(hl, DP_GOLDEN_CTRL_HASH);
    /* A corrupted image is refused, and no hash is claimed. */
    saved[100] ^= 1u;
    hl = 0;
    CU_ASSERT_EQUAL(dp_golden_ctrl_hash_loaded(saved, sizeof saved, DP_GOLDEN_CTRL_ITERATIONS, &hl), DP_E_FORMAT);
    CU_ASSERT_EQUAL(hl, 0u);
}

/* The stream reaches what the controller does: explorations, grasps, anticipations, clamps. */
static void test_stream_coverage(void)
{
    static dp_golden_ctrl_box_t box;
    CU_ASSERT_FATAL(dp_golden_ctrl_init(&box) == DP_OK);
    (void)dp_golden_ctrl_run(&box, DP_GOLDEN_CTRL_ITERATIONS, dp_ctrl_step);
    const dp_reactive_stats_t *r = &box.ctrl.reactive.stats;
    printf("\n    %u explorations, %u go_home (%u anticipated), %u CR clamps at 0", (unsigned)r->explorations,
           (unsigned)r->go_home, (unsigned)r->anticipations, (unsigned)box.ctrl.cereb.stats.cr_low);
    CU_ASSERT(r->explorations > 100);
    CU_ASSERT(r->go_home > 50);
    CU_ASSERT(r->anticipations > 10); /* the cerebellum learned to go home before the grasp */
    CU_ASSERT(r->explore_clipped > 0);
    CU_ASSERT(r->h_clamp > 0);
}

/* The firmware's const configs are the host boundary's conversions of the default, field for field. */
static void test_const_configs(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t fc;
    memset(&fc, 0, sizeof fc);
    CU_ASSERT_FATAL(dp_config_map_cereb(&cfg, &fc, NULL) == DP_OK);
    CU_ASSERT(memcmp(&fc, &dp_golden_cereb_config, sizeof fc) == 0);

    dp_reactive_config_t rc;
    memset(&rc, 0, sizeof rc);
    CU_ASSERT_FATAL(dp_config_map_reactive(&cfg, (uint32_t)cfg.seed, &rc, NULL) == DP_OK);
    const dp_reactive_config_t *g = &dp_golden_reactive_config;
    CU_ASSERT_EQUAL(rc.epsilon_q30, g->epsilon_q30);
    CU_ASSERT_EQUAL(rc.rehome_q30, g->rehome_q30);
    for (int a = 0; a < 2; ++a) {
        CU_ASSERT_EQUAL(rc.home_q24[a], g->home_q24[a]);
        CU_ASSERT_EQUAL(rc.area_min_q24[a], g->area_min_q24[a]);
        CU_ASSERT_EQUAL(rc.area_max_q24[a], g->area_max_q24[a]);
    }
    CU_ASSERT_EQUAL(rc.explore_mean_q24, g->explore_mean_q24);
    CU_ASSERT_EQUAL(rc.explore_std_q24, g->explore_std_q24);
    CU_ASSERT_EQUAL(rc.move_iterations, g->move_iterations);
    CU_ASSERT_EQUAL(rc.seed, g->seed);
    CU_ASSERT_EQUAL(rc.response, g->response);
    CU_ASSERT_EQUAL(rc.correct_q24, g->correct_q24);
    /* Every field, padding included (both are zero-filled): a field added later cannot be missed. */
    CU_ASSERT(memcmp(&rc, g, sizeof rc) == 0);
}

/* Deployment: the image the firmware links is the host's save, and weights_to_c writes it faithfully. */
static void test_weights_to_c(void)
{
    static uint8_t saved[DP_GOLDEN_SAVE_BYTES], built[DP_GOLDEN_SAVE_BYTES + 1];
    CU_ASSERT_FATAL(dp_golden_ctrl_save(DP_GOLDEN_SAVE_ITERATIONS, saved, sizeof saved) == sizeof saved);
    CU_ASSERT_EQUAL(read_file(XC "/gen/golden_weights.bin", built, sizeof built), sizeof saved);
    CU_ASSERT(memcmp(built, saved, sizeof saved) == 0);

    char dir[96];
    dp_test_tmpsub(dir, sizeof dir, "weights_to_c");
    char bin[128], src[128], cmd[512];
    static char out[1 << 16];
    snprintf(bin, sizeof bin, "%s/w.bin", dir);
    snprintf(src, sizeof src, "%s/w.c", dir);
    FILE *f = fopen(bin, "wb");
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT(fwrite(saved, 1, sizeof saved, f) == sizeof saved);
    fclose(f);
    snprintf(cmd, sizeof cmd, XC "/tools/weights_to_c %s dp_fw_weights %s", bin, src);
    CU_ASSERT_EQUAL(run_capture(cmd, out, sizeof out), 0);
    /* The same C source as the one the deployment images were built from. */
    snprintf(cmd, sizeof cmd, "cmp -s %s " XC "/gen/golden_weights.c", src);
    CU_ASSERT_EQUAL(run_capture(cmd, out, sizeof out), 0);
    /* Its bytes, read back from the text, are the saved ones. */
    size_t n = read_file(src, (uint8_t *)out, sizeof out - 1);
    out[n] = '\0';
    const char *p = strstr(out, "const uint8_t dp_fw_weights[1223] = {");
    CU_ASSERT_FATAL(p != NULL);
    size_t k = 0;
    while ((p = strstr(p, "0x")) != NULL && k < sizeof built) {
        built[k++] = (uint8_t)strtoul(p, NULL, 16);
        p += 2;
    }
    CU_ASSERT_EQUAL(k, sizeof saved);
    CU_ASSERT(memcmp(built, saved, sizeof saved) == 0);
    CU_ASSERT(strstr(out, "const size_t dp_fw_weights_size = 1223;") != NULL);

    /* A version-2 image (before the Q31 filter gains) is refused with its version named. */
    saved[4] = 2u;
    f = fopen(bin, "wb");
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT(fwrite(saved, 1, sizeof saved, f) == sizeof saved);
    fclose(f);
    remove(src);
    snprintf(cmd, sizeof cmd, XC "/tools/weights_to_c %s dp_fw_weights %s", bin, src);
    CU_ASSERT_EQUAL(run_capture(cmd, out, sizeof out), 1);
    CU_ASSERT(strstr(out, "image version 2; this build reads version 3") != NULL);
    CU_ASSERT(access(src, F_OK) != 0);
    saved[4] = 3u;

    /* A corrupted or truncated file is refused and nothing is written. */
    saved[40] ^= 0x10u;
    f = fopen(bin, "wb");
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT(fwrite(saved, 1, sizeof saved, f) == sizeof saved);
    fclose(f);
    remove(src);
    snprintf(cmd, sizeof cmd, XC "/tools/weights_to_c %s dp_fw_weights %s", bin, src);
    CU_ASSERT_EQUAL(run_capture(cmd, out, sizeof out), 1);
    CU_ASSERT(strstr(out, "weights_to_c:") != NULL);
    CU_ASSERT(access(src, F_OK) != 0);
    f = fopen(bin, "wb");
    CU_ASSERT_FATAL(f != NULL);
    CU_ASSERT(fwrite(saved, 1, 500, f) == 500);
    fclose(f);
    CU_ASSERT_EQUAL(run_capture(cmd, out, sizeof out), 1);
    snprintf(cmd, sizeof cmd, XC "/tools/weights_to_c %s 9bad_name %s", bin, src);
    CU_ASSERT_EQUAL(run_capture(cmd, out, sizeof out), 2);
    remove(bin);
    remove(src);
    rmdir(dir);
}

/* Every golden image under QEMU prints the host's hashes (a hang is killed by cross_qemu.sh's timeout). */
static void test_targets_golden(void)
{
    const uint32_t want_cereb = dp_golden_cereb_hash(DP_GOLDEN_ITERATIONS);
    const uint32_t want_edge = dp_golden_edge_hash();
    const uint32_t want_ctrl = dp_golden_ctrl_hash(DP_GOLDEN_CTRL_ITERATIONS);
    static char out[4096];
    for (size_t t = 0; t < N_TARGETS; ++t) {
        for (size_t o = 0; o < N_OPTS; ++o) {
            char cmd[256];
            snprintf(cmd, sizeof cmd, "sh scripts/cross_qemu.sh %s " XC "/%s-%s/golden.elf", targets[t], targets[t],
                     opts[o]);
            int st = run_capture(cmd, out, sizeof out);
            int f1, f2, f3, f4, f5, f6;
            uint32_t cereb = field(out, "DPHASH cereb", &f1), edge = field(out, "DPHASH edge", &f2);
            uint32_t ctrl = field(out, "DPHASH ctrl", &f3), probed = field(out, "DPHASH ctrl_probed", &f4);
            uint32_t stack = field(out, "DPINFO step_stack_bytes", &f5);
            uint32_t overflow = field(out, "DPINFO probe_overflow", &f6);
            int f7;
            uint32_t context = field(out, "DPHASH context", &f7); /* the contextual layer's stream (test_context) */
            int f8;
            uint32_t skin = field(out, "DPHASH skin", &f8); /* the skin decoder's stream (test_skin) */
            int ok = st == 0 && f1 && f2 && f3 && f4 && f5 && f6 && cereb == want_cereb && edge == want_edge &&
                     ctrl == want_ctrl && probed == want_ctrl && overflow == 0 && strstr(out, "DPDONE") != NULL && f7 &&
                     context == DP_GOLDEN_CONTEXT_HASH && f8 && skin == DP_GOLDEN_SKIN_HASH;
            printf("\n    %-6s -%s: %s, one dp_ctrl_step used %u B of stack", targets[t], opts[o],
                   ok ? "hashes equal the host's" : "MISMATCH", (unsigned)stack);
            if (!ok)
                printf(" (status %d)\n%s", st, out);
            CU_ASSERT(ok);
        }
    }
}

/* The perception's golden stream: every image under QEMU prints the host's hash (itself the committed one). */
static void test_targets_vision(void)
{
    static uint8_t img[DP_VISION_MAX_W * DP_VISION_MAX_H];
    static dp_vision_work_t work;
    const uint32_t want = dp_golden_vision_hash(img, &work);
    CU_ASSERT_EQUAL(want, DP_GOLDEN_VISION_HASH);
    static char out[4096];
    for (size_t t = 0; t < N_TARGETS; ++t)
        for (size_t o = 0; o < N_OPTS; ++o) {
            char cmd[256];
            snprintf(cmd, sizeof cmd, "sh scripts/cross_qemu.sh %s " XC "/%s-%s/vision.elf", targets[t], targets[t],
                     opts[o]);
            const int st = run_capture(cmd, out, sizeof out);
            int f1, f2;
            const uint32_t h = field(out, "DPHASH vision", &f1),
                           work_bytes = field(out, "DPINFO vision_work_bytes", &f2);
            const int ok = st == 0 && f1 && f2 && h == want && strstr(out, "DPDONE") != NULL;
            printf("\n    %-6s -%s: %s, %u B of work memory", targets[t], opts[o],
                   ok ? "vision hash equals the host's" : "MISMATCH", (unsigned)work_bytes);
            if (!ok)
                printf(" (status %d)\n%s", st, out);
            CU_ASSERT(ok);
        }
}

/* Every deployment image loads the host's saved bytes and continues exactly as the host does from them. */
static void test_targets_load(void)
{
    static uint8_t saved[DP_GOLDEN_SAVE_BYTES];
    CU_ASSERT_FATAL(dp_golden_ctrl_save(DP_GOLDEN_SAVE_ITERATIONS, saved, sizeof saved) == sizeof saved);
    uint32_t want = 0;
    CU_ASSERT_FATAL(dp_golden_ctrl_hash_loaded(saved, sizeof saved, DP_GOLDEN_CTRL_ITERATIONS, &want) == DP_OK);
    const uint32_t want_image = fnv1a_bytes(saved, sizeof saved);
    /* The contextual layer's bundle too (test_context checks it on the host). */
    static uint8_t bundle[DP_GOLDEN_CONTEXT_SAVE_BYTES];
    CU_ASSERT_FATAL(dp_golden_context_save(DP_GOLDEN_CONTEXT_SAVE_ITERATIONS, bundle, sizeof bundle) == sizeof bundle);
    uint32_t want_ctx = 0;
    CU_ASSERT_FATAL(dp_golden_context_hash_loaded(bundle, sizeof bundle, DP_GOLDEN_CONTEXT_ITERATIONS, &want_ctx) ==
                    DP_OK);
    const uint32_t want_bundle = fnv1a_bytes(bundle, sizeof bundle);
    static char out[4096];
    for (size_t t = 0; t < N_TARGETS; ++t) {
        for (size_t o = 0; o < N_OPTS; ++o) {
            char cmd[256];
            snprintf(cmd, sizeof cmd, "sh scripts/cross_qemu.sh %s " XC "/%s-%s/load.elf", targets[t], targets[t],
                     opts[o]);
            int st = run_capture(cmd, out, sizeof out);
            int f1, f2, f3;
            uint32_t image = field(out, "DPHASH image", &f1), load = field(out, "DPHASH load", &f2);
            uint32_t same_config = field(out, "DPINFO config_matches", &f3);
            int f4, f5, f6;
            uint32_t b_image = field(out, "DPHASH bundle_image", &f4), b_load = field(out, "DPHASH load_context", &f5);
            uint32_t b_config = field(out, "DPINFO bundle_config_matches", &f6);
            int ok = st == 0 && f1 && f2 && f3 && image == want_image && same_config == 1 && load == want &&
                     strstr(out, "DPDONE") != NULL && f4 && f5 && f6 && b_image == want_bundle && b_config == 1 &&
                     b_load == want_ctx;
            printf("\n    %-6s -%s: %s", targets[t], opts[o], ok ? "continues as the host" : "MISMATCH");
            if (!ok)
                printf(" (status %d)\n%s", st, out);
            CU_ASSERT(ok);
        }
    }
}

/* The tuned bases loops (Cortex-M0+, M4, M7) and skin module pass (M4, M7) against the plain C ones, on random
 * states, inputs and frames, under QEMU. */
static void test_targets_tuned(void)
{
    static const char *const tuned[] = {"m0plus", "m4", "m7"};
    static char out[4096];
    for (size_t t = 0; t < sizeof tuned / sizeof tuned[0]; ++t) {
        for (size_t o = 0; o < N_OPTS; ++o) {
            char cmd[256];
            snprintf(cmd, sizeof cmd, "sh scripts/cross_qemu.sh %s " XC "/%s-%s/tuned.elf", tuned[t], tuned[t],
                     opts[o]);
            int st = run_capture(cmd, out, sizeof out);
            int f1, f2, f3;
            uint32_t cases = field(out, "DPINFO tuned_cases", &f1), sats = field(out, "DPINFO tuned_saturations", &f2);
            uint32_t mismatches = field(out, "DPINFO tuned_mismatches", &f3);
            int f4, f5, f6; /* the skin's module pass (tests/support/tuned_check_skin.c) */
            uint32_t skin_cases = field(out, "DPINFO skin_cases", &f4),
                     touched = field(out, "DPINFO skin_touched", &f5);
            uint32_t skin_mismatches = field(out, "DPINFO skin_mismatches", &f6);
            /* The random cases reach the clamps too (w_max down to 1 LSB, gains up to ±0.975 and beyond). */
            int ok = st == 0 && f1 && f2 && f3 && cases >= 1000 && sats > 0 && mismatches == 0 &&
                     strstr(out, "DPDONE") != NULL && f4 && f5 && f6 && skin_cases >= 100 && touched > 0 &&
                     skin_mismatches == 0;
            printf("\n    %-6s -%s: %u cases, %u clamps, %u differences; skin: %u frames, %u touched modules, %u "
                   "differences",
                   tuned[t], opts[o], (unsigned)cases, (unsigned)sats, (unsigned)mismatches, (unsigned)skin_cases,
                   (unsigned)touched, (unsigned)skin_mismatches);
            if (!ok)
                printf(" (status %d)\n%s", st, out);
            CU_ASSERT(ok);
        }
    }
}

/* make cross's check catches floating point, the heap, stdio and division, as helpers and as instructions. */
static void test_forbidden_check(void)
{
    char dir[96];
    dp_test_tmpsub(dir, sizeof dir, "forbid");
    static const struct {
        const char *what, *code, *expect;
    } bad[] = {
        {"float", "float f(float x) { return x * 2.5f; }", "floating"},
        {"double", "double f(int x) { return (double)x / 3.0; }", "floating"},
        {"heap", "#include <stdlib.h>\nvoid *f(unsigned n) { return malloc(n); }", "heap"},
        {"stdio", "#include <stdio.h>\nint f(int x) { return printf(\"%d\", x); }", "stdio"},
        {"division", "int f(int a, int b) { return a / b; }", "division"},
        {"modulo", "unsigned long long f(unsigned long long a, unsigned long long b) { return a % b; }", "division"},
    };
    static const struct {
        const char *target, *cc;
    } tc[] = {
        {"m0plus", "arm-none-eabi-gcc -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft"},
        {"m4", "arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16"},
        {"rv32", "riscv64-unknown-elf-gcc -march=rv32imac -mabi=ilp32 --specs=picolibc.specs"},
    };
    static char out[8192];
    char cmd[1024];
    for (size_t t = 0; t < sizeof tc / sizeof tc[0]; ++t) {
        for (size_t b = 0; b < sizeof bad / sizeof bad[0]; ++b) {
            char src[128], obj[128];
            snprintf(src, sizeof src, "%s/%s.c", dir, bad[b].what);
            snprintf(obj, sizeof obj, "%s/%s-%s.o", dir, tc[t].target, bad[b].what);
            FILE *f = fopen(src, "w");
            CU_ASSERT_FATAL(f != NULL);
            fprintf(f, "%s\n", bad[b].code);
            fclose(f);
            snprintf(cmd, sizeof cmd, "%s -O2 -c %s -o %s", tc[t].cc, src, obj);
            CU_ASSERT_FATAL(run_capture(cmd, out, sizeof out) == 0);
            snprintf(cmd, sizeof cmd, "sh scripts/cross_forbid.sh %s %s", tc[t].target, obj);
            int st = run_capture(cmd, out, sizeof out);
            int ok = st == 1 && strstr(out, bad[b].expect) != NULL;
            if (!ok)
                printf("\n    %s %s: status %d: %s", tc[t].target, bad[b].what, st, out);
            CU_ASSERT(ok);
            remove(src);
            remove(obj);
        }
        /* The core itself passes. */
        snprintf(cmd, sizeof cmd, "sh scripts/cross_forbid.sh %s $(cat " XC "/%s-Os/core.list)", tc[t].target,
                 tc[t].target);
        CU_ASSERT_EQUAL(run_capture(cmd, out, sizeof out), 0);
    }
    rmdir(dir);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("embedded", NULL, NULL);
    CU_add_test(s, "host golden hashes equal the committed ones", test_host_hashes);
    CU_add_test(s, "the controller stream covers the reactive layer", test_stream_coverage);
    CU_add_test(s, "const configs equal the host conversion", test_const_configs);
    CU_add_test(s, "weights_to_c: the deployed bytes are the saved ones", test_weights_to_c);
    CU_add_test(s, "golden firmware under QEMU, every target and level", test_targets_golden);
    CU_add_test(s, "deployment firmware continues as the host", test_targets_load);
    CU_add_test(s, "perception firmware under QEMU equals the host, every target and level", test_targets_vision);
    CU_add_test(s, "tuned M0+/M4/M7 bases loops equal the plain C, bit for bit", test_targets_tuned);
    CU_add_test(s, "the cross check rejects float, heap, stdio, division", test_forbidden_check);
    return dp_cu_run();
}
