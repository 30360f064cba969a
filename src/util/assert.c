/* The host's assertion hook: say where, then abort. */
#include "dacpaint/assert.h"

#include <stdio.h>
#include <stdlib.h>

void dp_assert_failed(const char *file, int line, const char *expr)
{
    fprintf(stderr, "dacpaint: assertion failed at %s:%d: %s\n", file, line, expr);
    abort();
}
