/* The event stream's rows as JSON text (private to src/live and its test): bounded, non-finite values as null. */
#ifndef DACPAINT_LIVE_FORMAT_H
#define DACPAINT_LIVE_FORMAT_H

#include <stddef.h>

#include "dacpaint/trace.h"

/*
 * One row as the page reads it: [k, x, y, inside, cs, us, cr, h, mode, q0, q1, q2, shape], NaN and
 * infinities as null (JSON has no form for them). Its length, or 0 when it does not fit in cap bytes
 * with its NUL (then nothing of it counts).
 */
size_t dp_live_format_row(char *buf, size_t cap, const dp_trace_row_t *r);

/*
 * The rows [*cursor, n_rows) that fit into buf (cap bytes) as one event, "id: N\ndata: [...]\n\n",
 * N the cursor after them (what a reconnection sends back as Last-Event-ID); *cursor advanced. Its
 * length; 0 when not even one row fits (the cursor then stays).
 */
size_t dp_live_format_batch(char *buf, size_t cap, const dp_trace_row_t *rows, size_t *cursor, size_t n_rows);

#endif
