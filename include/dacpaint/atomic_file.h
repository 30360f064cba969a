/* Output files written whole or not at all: write to a temporary beside the target, then rename. */
#ifndef DACPAINT_ATOMIC_FILE_H
#define DACPAINT_ATOMIC_FILE_H

#include <stdio.h>

typedef struct {
    FILE *f;         /* write here */
    char tmp[4096];  /* the temporary's path */
    char path[4096]; /* the final path */
} dp_atomic_file_t;

/* Opens a temporary file "<path>.tmp.<pid>" for writing. Returns 0, or -1 with errno set. */
int dp_atomic_open(dp_atomic_file_t *a, const char *path);
/* Flushes, syncs and renames onto the final path. On any failure removes the temporary; -1, errno set. */
int dp_atomic_commit(dp_atomic_file_t *a);
/* Closes and removes the temporary (the final path is untouched). */
void dp_atomic_abort(dp_atomic_file_t *a);

#endif
