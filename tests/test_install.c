/* CUnit suite of make install: a staged and a direct install, outside programs built against them with pkg-config, uninstall. */
#include <CUnit/CUnit.h>
#include <dirent.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "dacpaint/cereb.h"
#include "dacpaint/coeffs.h"
#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "support/cu_run.h"
#include "support/tmpdir.h"

static char tmp[64];

/*
 * The outside programs' code, compiled here as well (so that the expected output comes from the
 * same lines) and written out as the outside program's source. No preprocessor lines inside.
 */
#define OUTSIDE(name, ...)                                                                                             \
    __VA_ARGS__                                                                                                        \
    static const char name[] = #__VA_ARGS__;

/* The host path: default config, the host boundary, the cerebellum; CR every 250 steps of a repeating episode. */
OUTSIDE(outside_full_code, static int outside_full(FILE *out) {
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t cc;
    dp_error_t why;
    if (dp_config_map_cereb(&cfg, &cc, &why) != DP_OK) {
        fprintf(out, "coeffs: %s\n", why.message);
        return 1;
    }
    static dp_cereb_basis_t basis[DP_CEREB_MAX_BASES];
    static uint8_t cs_ring[DP_CEREB_MAX_DELAY];
    static int32_t cr_ring[DP_CEREB_MAX_DELAY];
    dp_cereb_mem_t mem = {basis, DP_CEREB_MAX_BASES, cs_ring, cr_ring, DP_CEREB_MAX_DELAY};
    static dp_cereb_t c;
    if (dp_cereb_init(&c, &cc, mem) != DP_OK)
        return 1;
    for (int k = 0; k < 3000; ++k) {
        int phase = k % 100;
        uint8_t cs = (uint8_t)(phase < 40 ? 0x1F >> (phase / 10) : 0);
        int32_t us = phase >= 25 && phase < 40 ? DP_Q30_ONE / 10 * 9 : 0;
        dp_cereb_out_t o;
        dp_cereb_step(&c, cs, us, &o);
        if (k % 100 == 30)
            fprintf(out, "k %d CR %.9f e %.9f\n", k, dp_q30_to_double(o.cr_q30), dp_q30_to_double(o.e_q30));
    }
    return 0;
})

/* The core alone, as firmware uses it: a config in the core's formats, no host function called. */
OUTSIDE(outside_core_code, static int outside_core(FILE *out) {
    static dp_cereb_config_t cc;
    cc.n_replicas = 2;
    for (int i = 0; i < DP_CEREB_N_CS; ++i)
        cc.threshold_q24[i] = (i + 1) * (DP_Q24_ONE / 200);
    cc.c_rise_q31[0] = 20000 << 15;
    cc.c_decay_q31[0] = 5000 << 15;
    cc.c_rise_q31[1] = 8000 << 15;
    cc.c_decay_q31[1] = 1500 << 15;
    cc.delay = 5;
    cc.eta_q31 = 1 << 24;
    cc.k_noi_q30 = DP_Q30_ONE / 4;
    cc.w_max_q28 = DP_Q28_ONE;
    static dp_cereb_basis_t basis[2 * DP_CEREB_N_CS];
    static uint8_t cs_ring[5];
    static int32_t cr_ring[5];
    dp_cereb_mem_t mem = {basis, 2 * DP_CEREB_N_CS, cs_ring, cr_ring, 5};
    static dp_cereb_t c;
    if (dp_cereb_init(&c, &cc, mem) != DP_OK)
        return 1;
    int32_t cr_sum = 0;
    for (int k = 0; k < 2000; ++k) {
        int32_t d = (k % 60) * (DP_Q24_ONE / 1000);
        dp_cereb_out_t o;
        dp_cereb_step(&c, dp_cereb_cs_from_distance(&cc, d), k % 60 > 50 ? DP_Q30_ONE : 0, &o);
        cr_sum = (int32_t)((cr_sum + (o.cr_q30 >> 10)) & 0x3FFFFFFF);
    }
    fprintf(out, "core CR sum %ld w_sat %lu\n", (long)cr_sum, (unsigned long)c.stats.w_sat);
    return 0;
})

static int sh(const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* make from the top of the tree, as a user types it: no flags (nor SAN=1 of the sanitizer pass) inherited from an enclosing make. */
static int make(const char *target, const char *vars)
{
    return sh("env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL -u SAN -u BUILD make -s --no-print-directory %s %s >> %s/make.log 2>&1", target,
              vars, tmp);
}

static size_t slurp(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return (size_t)-1;
    size_t n = fread(buf, 1, cap - 1, f);
    buf[n] = '\0';
    fclose(f);
    return n;
}

static int same_file(const char *a, const char *b)
{
    static char x[1 << 22], y[1 << 22];
    size_t na = slurp(a, x, sizeof x), nb = slurp(b, y, sizeof y);
    return na != (size_t)-1 && na == nb && memcmp(x, y, na) == 0;
}

/* Entries under dir, recursively, as paths relative to it ("usr", "usr/lib", ...); returns the count. */
static int walk(const char *dir, const char *rel, char out[][256], int n, int cap)
{
    char path[512];
    snprintf(path, sizeof path, "%s%s%s", dir, rel[0] ? "/" : "", rel);
    DIR *d = opendir(path);
    if (!d)
        return n;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        char sub[256];
        snprintf(sub, sizeof sub, "%s%s%.200s", rel, rel[0] ? "/" : "", e->d_name);
        if (n < cap)
            snprintf(out[n], 256, "%s", sub);
        ++n;
        n = walk(dir, sub, out, n, cap);
    }
    closedir(d);
    return n;
}

static void write_program(const char *path, const char *code, const char *fn)
{
    FILE *f = fopen(path, "w");
    CU_ASSERT_FATAL(f != NULL);
    fprintf(f, "/* An outside program built against an installed dacpaint. */\n"
               "#include <stdint.h>\n#include <stdio.h>\n\n"
               "#include \"dacpaint/cereb.h\"\n#include \"dacpaint/coeffs.h\"\n#include \"dacpaint/config.h\"\n"
               "#include \"dacpaint/config_map.h\"\n\n"
               "%s\n\nint main(void)\n{\n    return %s(stdout);\n}\n",
               code, fn);
    fclose(f);
}

/* Builds one outside program with the flags pkg_config prints, runs it; 1 when its output is the one computed here. */
static int build_and_run(const char *name, const char *code, const char *fn, int (*run_here)(FILE *),
                         const char *pkg_config)
{
    char src[160], exe[160], out_path[160], got[4096], want[4096];
    snprintf(src, sizeof src, "%s/%s.c", tmp, name);
    snprintf(exe, sizeof exe, "%s/%s", tmp, name);
    snprintf(out_path, sizeof out_path, "%s/%s.out", tmp, name);
    write_program(src, code, fn);
    int rc = sh("cc -std=c11 -Wall -Wextra -Werror -o %s %s $(%s) >> %s/build.log 2>&1", exe, src, pkg_config, tmp);
    CU_ASSERT_EQUAL(rc, 0);
    if (rc != 0) {
        sh("tail -n 20 %s/build.log", tmp);
        return 0;
    }
    CU_ASSERT_EQUAL(sh("%s > %s", exe, out_path), 0);
    size_t n = slurp(out_path, got, sizeof got);
    FILE *m = fmemopen(want, sizeof want, "w");
    CU_ASSERT_FATAL(m != NULL);
    CU_ASSERT_EQUAL(run_here(m), 0);
    fclose(m);
    int same = n != (size_t)-1 && strcmp(got, want) == 0 && n > 20;
    const char *last = NULL;
    for (size_t i = 0; n != (size_t)-1 && i + 1 < n; ++i)
        if (got[i] == '\n')
            last = got + i;
    printf("\n    %s: %zu bytes of output, %s; last line: %.*s", name, n, same ? "as computed here" : "DIFFERS",
           (int)strcspn(last ? last + 1 : got, "\n"), last ? last + 1 : got);
    return same;
}

static void test_staged_install(void)
{
    char stage[128], vars[300], pkg[600];
    snprintf(stage, sizeof stage, "%s/stage", tmp);
    snprintf(vars, sizeof vars, "PREFIX=/usr DESTDIR=%s", stage);
    CU_ASSERT_EQUAL_FATAL(make("install", vars), 0);

    /* Every public header and both libraries, byte for byte. */
    static char names[256][256];
    int n_hdr = 0, same = 0;
    DIR *d = opendir("include/dacpaint");
    CU_ASSERT_FATAL(d != NULL);
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len < 3 || strcmp(e->d_name + len - 2, ".h") != 0)
            continue;
        char a[300], b[400];
        snprintf(a, sizeof a, "include/dacpaint/%.200s", e->d_name);
        snprintf(b, sizeof b, "%s/usr/include/dacpaint/%.200s", stage, e->d_name);
        ++n_hdr;
        same += same_file(a, b);
    }
    closedir(d);
    CU_ASSERT(n_hdr > 10);
    CU_ASSERT_EQUAL(same, n_hdr);
    char b[300];
    snprintf(b, sizeof b, "%s/usr/lib/libdacpaint.a", stage);
    CU_ASSERT(same_file("build/lib/libdacpaint.a", b));
    snprintf(b, sizeof b, "%s/usr/lib/libdacpaint_core.a", stage);
    CU_ASSERT(same_file("build/lib/libdacpaint_core.a", b));
    char pc[4096];
    snprintf(b, sizeof b, "%s/usr/lib/pkgconfig/dacpaint.pc", stage);
    CU_ASSERT(slurp(b, pc, sizeof pc) != (size_t)-1 && strstr(pc, "\nprefix=/usr\n") != NULL);
    int n_all = walk(stage, "", names, 0, 256);
    printf("\n    staged: %d headers, 2 libraries, dacpaint.pc; %d entries under DESTDIR", n_hdr, n_all);

    /* Built against the staged copy: pkg-config told where the staged prefix is. */
    snprintf(pkg, sizeof pkg,
             "PKG_CONFIG_PATH=%s/usr/lib/pkgconfig pkg-config --define-variable=prefix=%s/usr --cflags --libs "
             "--static dacpaint",
             stage, stage);
    CU_ASSERT(build_and_run("outside_full", outside_full_code, "outside_full", outside_full, pkg));

    CU_ASSERT_EQUAL(make("uninstall", vars), 0);
    n_all = walk(stage, "", names, 0, 256);
    printf("\n    after uninstall: %d entries under DESTDIR (%s)", n_all, n_all > 0 ? names[0] : "none");
    CU_ASSERT_EQUAL(n_all, 1); /* the prefix itself, usr/, is left */
    CU_ASSERT(n_all >= 1 && strcmp(names[0], "usr") == 0);
}

static void test_direct_install(void)
{
    char prefix[128], vars[300], pkg[400];
    snprintf(prefix, sizeof prefix, "%s/prefix", tmp);
    snprintf(vars, sizeof vars, "PREFIX=%s", prefix);
    CU_ASSERT_EQUAL_FATAL(make("install", vars), 0);
    /* Every installed header compiles on its own from the installed tree, as C (the project's host dialect) and C++. */
    char incdir[200];
    snprintf(incdir, sizeof incdir, "%s/include/dacpaint", prefix);
    DIR *d = opendir(incdir);
    CU_ASSERT_FATAL(d != NULL);
    struct dirent *e;
    int headers = 0, alone = 0;
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len < 3 || strcmp(e->d_name + len - 2, ".h") != 0)
            continue;
        ++headers;
        int c = sh("echo '#include \"dacpaint/%.100s\"' | cc -std=c11 -D_POSIX_C_SOURCE=200809L -Wall -Wextra -Werror "
                   "-fsyntax-only -I%s/include -x c - >> %s/build.log 2>&1",
                   e->d_name, prefix, tmp);
        int cxx = sh("echo '#include \"dacpaint/%.100s\"' | c++ -std=c++17 -Wall -Wextra -Werror -fsyntax-only "
                     "-I%s/include -x c++ - >> %s/build.log 2>&1",
                     e->d_name, prefix, tmp);
        alone += c == 0 && cxx == 0;
        if (c != 0 || cxx != 0)
            printf("\n    installed %s does not compile alone (C %d, C++ %d)", e->d_name, c, cxx);
    }
    closedir(d);
    printf("\n    %d of %d installed headers compile alone as C11 and C++17", alone, headers);
    CU_ASSERT(headers > 10);
    CU_ASSERT_EQUAL(alone, headers);

    /* The .pc as installed, nothing redefined; the core-only program needs the assert hook from libdacpaint. */
    snprintf(pkg, sizeof pkg, "PKG_CONFIG_PATH=%s/lib/pkgconfig pkg-config --cflags --libs --static dacpaint", prefix);
    CU_ASSERT(build_and_run("outside_core", outside_core_code, "outside_core", outside_core, pkg));
    CU_ASSERT(build_and_run("outside_full2", outside_full_code, "outside_full", outside_full, pkg));
    CU_ASSERT_EQUAL(make("uninstall", vars), 0);
    static char names[64][256];
    int n = walk(prefix, "", names, 0, 64);
    printf("\n    after uninstall: %d entries under PREFIX", n);
    CU_ASSERT_EQUAL(n, 0);
}

static int suite_init(void)
{
    dp_test_tmpsub(tmp, sizeof tmp, "install");
    return 0;
}

static int suite_clean(void)
{
    return sh("rm -rf %s", tmp) == 0 ? 0 : -1;
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("install", suite_init, suite_clean);
    CU_add_test(s, "install into DESTDIR, build against it, uninstall leaves nothing", test_staged_install);
    CU_add_test(s, "install into PREFIX, core-only and host programs link, uninstall", test_direct_install);
    return dp_cu_run();
}
