/* cereb_replay's CSV rows: exactly seven fields, cs as 0 or 1, k an integer, us a decimal in [0, 1]. */
#include "dacpaint/replay.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dacpaint/num.h"

static size_t trim_cr(const char *line, size_t len)
{
    return len > 0 && line[len - 1] == '\r' ? len - 1 : len;
}

int dp_replay_check_header(const char *line, size_t len, dp_error_t *err)
{
    len = trim_cr(line, len);
    if (len == strlen(DP_REPLAY_HEADER) && memcmp(line, DP_REPLAY_HEADER, len) == 0)
        return 0;
    dp_error_set(err, "header must be '%s'", DP_REPLAY_HEADER);
    return -1;
}

int dp_replay_parse_row(const char *line, size_t len, dp_replay_row_t *row, dp_error_t *err)
{
    static const char *const names[7] = {"k", "cs0", "cs1", "cs2", "cs3", "cs4", "us"};
    len = trim_cr(line, len);
    if (len == 0) {
        dp_error_set(err, "empty row");
        return -1;
    }
    if (memchr(line, '\0', len)) {
        dp_error_set(err, "NUL byte in the row");
        return -1;
    }
    dp_replay_row_t r = {0, 0, 0.0};
    size_t start = 0;
    for (int f = 0; f < 7; ++f) {
        const char *sep = memchr(line + start, ',', len - start);
        size_t end = sep ? (size_t)(sep - line) : len;
        if ((f < 6 && !sep) || (f == 6 && sep)) {
            dp_error_set(err, "expected 7 fields (%s)", DP_REPLAY_HEADER);
            return -1;
        }
        const char *s = line + start;
        size_t n = end - start;
        if (f == 0) {
            if (dp_num_parse_integer(s, n, &r.k) != DP_NUM_OK) {
                dp_error_set(err, "field 1 (k): not an integer");
                return -1;
            }
        } else if (f < 6) {
            if (n != 1 || (s[0] != '0' && s[0] != '1')) {
                dp_error_set(err, "field %d (%s): must be 0 or 1", f + 1, names[f]);
                return -1;
            }
            if (s[0] == '1')
                r.cs = (uint8_t)(r.cs | (1u << (f - 1)));
        } else {
            if (dp_num_parse_double(s, n, &r.us) != DP_NUM_OK || !isfinite(r.us)) {
                dp_error_set(err, "field 7 (us): not a decimal number");
                return -1;
            }
            if (r.us < 0.0 || r.us > 1.0) {
                dp_error_set(err, "field 7 (us): %.17g is outside [0, 1]", r.us);
                return -1;
            }
        }
        start = end + 1;
    }
    *row = r;
    return 0;
}
