/* libFuzzer target: the YAML config loader, its checks, and the write -> load round trip. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/config.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A harness finding: say what, then abort so that libFuzzer keeps the input as a crash. */
static void fail(const char *what, const dp_error_t *err)
{
    fprintf(stderr, "fuzz_config: %s", what);
    if (err)
        fprintf(stderr, " [%s:%lu:%lu: %s]", err->file, err->line, err->column, err->message);
    fputc('\n', stderr);
    abort();
}

/*
 * A rejection must be one line naming a place the input has. libyaml starts a line at every LF,
 * CR, NEL (C2 85) and LS/PS (E2 80 A8/A9), so counting those bytes bounds the line number of
 * UTF-8 text; a column is at most one per byte since the last LF. At the end of a text whose last
 * line has no line break libyaml adds one, so "end of input" may be the line after the last, column
 * 1. UTF-16 input (a BOM) is only bounded by its size.
 */
static void check_error(const dp_error_t *err, const uint8_t *data, size_t size, const char *name)
{
    size_t len = strnlen(err->message, sizeof err->message);
    if (len == 0 || len == sizeof err->message)
        fail("rejected without a message (or an unterminated one)", err);
    if (strchr(err->message, '\n') || strchr(err->message, '\r'))
        fail("the error message spans more than one line", err);
    if (strcmp(err->file, name) != 0)
        fail("the error names another file", err);
    if (err->line == 0) {
        if (err->column != 0)
            fail("a column without a line", err);
        return;
    }
    size_t breaks = 0, longest = 0, run = 0;
    for (size_t i = 0; i < size; ++i) {
        breaks += data[i] == '\n' || data[i] == '\r' || data[i] == 0x85 || data[i] == 0xE2;
        run = data[i] == '\n' ? 0 : run + 1;
        longest = run > longest ? run : longest;
    }
    const int utf16 = size >= 2 && ((data[0] == 0xFF && data[1] == 0xFE) || (data[0] == 0xFE && data[1] == 0xFF));
    const size_t max_line = utf16 ? size + 1 : breaks + 1, max_column = utf16 ? size + 1 : longest + 1;
    const int open_end = size > 0 && data[size - 1] != '\n' && data[size - 1] != '\r';
    if (open_end && err->line == max_line + 1 && err->column == 1)
        return;
    if (err->column == 0 || err->line > max_line || err->column > max_column)
        fail("line or column outside the input", err);
}

/* The written text loaded back on the defaults: it must load, check and be the identical struct. */
static void round_trip(const dp_config_t *cfg)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        abort(); /* out of memory: not a finding */
    if (dp_config_write(cfg, f) != 0)
        fail("dp_config_write failed on a config that loaded", NULL);
    if (fclose(f) != 0)
        abort();

    dp_config_t back;
    dp_config_default(&back);
    dp_error_t err;
    if (dp_config_load_string(&back, text, len, "written", &err) != 0) {
        fprintf(stderr, "---- written text ----\n%.*s----\n", (int)len, text);
        fail("the written config does not load back", &err);
    }
    if (dp_config_check(&back, &err) != 0)
        fail("the written config loads but fails dp_config_check", &err);
    /* Both structs start from dp_config_default's memset and are filled field by field, so padding agrees too. */
    if (memcmp(&back, cfg, sizeof back) != 0) {
        const unsigned char *a = (const unsigned char *)cfg, *b = (const unsigned char *)&back;
        size_t at = 0;
        while (a[at] == b[at])
            ++at;
        fprintf(stderr, "---- written text ----\n%.*s----\nfirst differing byte at offset %zu of dp_config_t\n",
                (int)len, text, at);
        fail("the written config loads back to a different struct", NULL);
    }
    /* And writing is a fixed point: the second text equals the first. */
    char *text2 = NULL;
    size_t len2 = 0;
    f = open_memstream(&text2, &len2);
    if (!f)
        abort();
    if (dp_config_write(&back, f) != 0 || fclose(f) != 0)
        fail("dp_config_write failed on the reloaded config", NULL);
    if (len2 != len || memcmp(text, text2, len) != 0)
        fail("writing the reloaded config gives another text", NULL);
    free(text);
    free(text2);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char name[] = "fuzz.yaml";
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_config_t before = cfg;
    dp_error_t err;
    memset(&err, 0x5a, sizeof err); /* the loader must fill every part it reports */
    if (dp_config_load_string(&cfg, (const char *)data, size, name, &err) != 0) {
        check_error(&err, data, size, name);
        if (memcmp(&cfg, &before, sizeof cfg) != 0)
            fail("a rejected load changed the caller's config", &err);
        return 0;
    }
    dp_error_t err2;
    if (dp_config_check(&cfg, &err2) != 0)
        fail("a config that loaded fails dp_config_check", &err2);
    round_trip(&cfg);
    return 0;
}
