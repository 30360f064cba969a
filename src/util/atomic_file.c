/* Output files written whole or not at all (see atomic_file.h). */
#include "dacpaint/atomic_file.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int dp_atomic_open(dp_atomic_file_t *a, const char *path)
{
    memset(a, 0, sizeof *a);
    size_t n = strlen(path);
    if (n + 32 >= sizeof a->tmp) {
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(a->path, path, n + 1);
    snprintf(a->tmp, sizeof a->tmp, "%s.tmp.%ld", path, (long)getpid());
    a->f = fopen(a->tmp, "wb");
    return a->f ? 0 : -1;
}

int dp_atomic_commit(dp_atomic_file_t *a)
{
    int failed = 0;
    if (fflush(a->f) != 0 || ferror(a->f))
        failed = 1;
    if (!failed && fsync(fileno(a->f)) != 0)
        failed = 1;
    int saved = errno;
    if (fclose(a->f) != 0 && !failed) {
        failed = 1;
        saved = errno;
    }
    a->f = NULL;
    if (!failed && rename(a->tmp, a->path) != 0) {
        failed = 1;
        saved = errno;
    }
    if (failed) {
        remove(a->tmp);
        errno = saved;
        return -1;
    }
    return 0;
}

void dp_atomic_abort(dp_atomic_file_t *a)
{
    if (a->f)
        fclose(a->f);
    a->f = NULL;
    remove(a->tmp);
}
