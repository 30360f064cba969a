/* Output files by the one rule of atomic_file.h: regular files whole or not at all, everything else written through. */
#define _DEFAULT_SOURCE /* realpath (XSI), statfs */
#include "dacpaint/atomic_file.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#ifdef __linux__
#include <sys/vfs.h>
#define PROC_FS_MAGIC 0x9fa0 /* linux/magic.h PROC_SUPER_MAGIC */
#endif

#define MAX_LINKS 40 /* as the kernel's own limit on a chain of symlinks (ELOOP) */

/* dir of path into out ("." when path has no slash); -1 when it does not fit. */
static int dir_of(const char *path, char *out, size_t cap)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return snprintf(out, cap, ".") < (int)cap ? 0 : -1;
    size_t n = slash == path ? 1 : (size_t)(slash - path);
    if (n >= cap)
        return -1;
    memcpy(out, path, n);
    out[n] = '\0';
    return 0;
}

/*
 * 1 when the folder of path is /proc (or below): its links (/proc/self/fd/1 behind /dev/stdout, /dev/fd/N)
 * are a process's open files, not names: their text ("pipe:[123]", "/x (deleted)") is no path to rename onto.
 */
static int in_proc(const char *path)
{
    char dir[4096];
    if (dir_of(path, dir, sizeof dir) != 0)
        return 0;
#ifdef __linux__
    struct statfs fs;
    if (statfs(dir, &fs) == 0)
        return fs.f_type == PROC_FS_MAGIC;
#endif
    char real[PATH_MAX];
    return realpath(dir, real) && strncmp(real, "/proc/", 6) == 0;
}

/* 1 when the folder of path is /dev (or below): no temporary and no new file is ever made there. */
static int in_dev(const char *path)
{
    char dir[4096], real[PATH_MAX];
    if (dir_of(path, dir, sizeof dir) != 0 || !realpath(dir, real))
        return 0;
    return strcmp(real, "/dev") == 0 || strncmp(real, "/dev/", 5) == 0;
}

/*
 * Follows a chain of symlinks from path to the name it finally refers to (which may not exist yet).
 * *proc is set when the chain goes through /proc (see in_proc): the caller then writes through.
 */
static int resolve_links(const char *path, char *out, size_t cap, int *proc)
{
    *proc = 0;
    if (strlen(path) >= cap) {
        errno = ENAMETOOLONG;
        return -1;
    }
    strcpy(out, path);
    for (int hops = 0;; ++hops) {
        struct stat st;
        if (lstat(out, &st) != 0 || !S_ISLNK(st.st_mode))
            return 0; /* absent or not a link: this is the file */
        if (in_proc(out)) {
            *proc = 1;
            return 0;
        }
        if (hops == MAX_LINKS) {
            errno = ELOOP;
            return -1;
        }
        char link[4096];
        ssize_t n = readlink(out, link, sizeof link - 1);
        if (n < 0)
            return -1;
        link[n] = '\0';
        char next[4096];
        char dir[4096];
        if (link[0] == '/') {
            if ((size_t)n >= sizeof next)
                goto too_long;
            strcpy(next, link);
        } else if (dir_of(out, dir, sizeof dir) != 0 ||
                   snprintf(next, sizeof next, "%s/%s", dir, link) >= (int)sizeof next) {
            goto too_long;
        }
        if (strlen(next) >= cap)
            goto too_long;
        strcpy(out, next);
    }
too_long:
    errno = ENAMETOOLONG;
    return -1;
}

/* 1 when st is the file behind descriptor fd (so "/dev/stdout" shares stdout's buffer and position). */
static int same_file(const struct stat *st, int fd)
{
    struct stat o;
    return fstat(fd, &o) == 0 && o.st_dev == st->st_dev && o.st_ino == st->st_ino;
}

/* Written through: the name is opened as it is (the kernel follows its links), never renamed over. */
static int open_direct(dp_atomic_file_t *a, const char *path, const struct stat *st)
{
    a->direct = 1;
    snprintf(a->path, sizeof a->path, "%s", path);
    if (same_file(st, STDOUT_FILENO)) {
        a->f = stdout;
        return 0;
    }
    if (same_file(st, STDERR_FILENO)) {
        a->f = stderr;
        return 0;
    }
    a->f = fopen(path, "wb"); /* a FIFO blocks here until a reader opens it, as a shell redirection does */
    return a->f ? 0 : -1;
}

int dp_atomic_open(dp_atomic_file_t *a, const char *path)
{
    memset(a, 0, sizeof *a);
    if (strcmp(path, "-") == 0) {
        a->f = stdout;
        a->direct = 1;
        snprintf(a->path, sizeof a->path, "-");
        return 0;
    }
    if (path[0] == '\0') {
        errno = ENOENT;
        return -1;
    }
    struct stat st;
    int exists = stat(path, &st) == 0; /* through every link */
    if (!exists && errno != ENOENT)
        return -1; /* ENOTDIR (a path under a regular file), EACCES, ELOOP, ...: said as it is */
    if (exists && S_ISDIR(st.st_mode)) {
        errno = EISDIR;
        return -1;
    }
    if (exists && !S_ISREG(st.st_mode)) /* a device, FIFO or socket: written through, never replaced */
        return open_direct(a, path, &st);
    int proc = 0;
    if (resolve_links(path, a->path, sizeof a->path - 32, &proc) != 0)
        return -1;
    if (proc) { /* an open file of a process (/dev/stdout into a file): written there, never renamed over */
        if (!exists) {
            errno = ENOENT;
            return -1;
        }
        return open_direct(a, path, &st);
    }
    if (in_dev(a->path)) {
        if (!exists) { /* a new name in /dev is a typo for a device, never a file to create */
            a->path[0] = '\0';
            errno = EPERM;
            return -1;
        }
        return open_direct(a, path, &st); /* a regular file in /dev (a damaged /dev/null): no temporary there */
    }
    if (snprintf(a->tmp, sizeof a->tmp, "%s.tmp.%ld", a->path, (long)getpid()) >= (int)sizeof a->tmp) {
        a->tmp[0] = '\0';
        errno = ENAMETOOLONG;
        return -1;
    }
    int fd = open(a->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0 && errno == EEXIST) { /* a stale one of a dead process with our pid: ours to replace */
        struct stat old;
        if (lstat(a->tmp, &old) == 0 && S_ISREG(old.st_mode) && unlink(a->tmp) == 0)
            fd = open(a->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        else
            errno = EEXIST;
    }
    if (fd < 0) {
        a->tmp[0] = '\0';
        return -1;
    }
    /* Replacing a file keeps its permissions (a read-only result stays read-only to others). */
    if (exists)
        (void)fchmod(fd, st.st_mode & 07777);
    a->f = fdopen(fd, "wb");
    if (!a->f) {
        int saved = errno;
        close(fd);
        unlink(a->tmp);
        a->tmp[0] = '\0';
        errno = saved;
        return -1;
    }
    return 0;
}

/* The folder's entry for the new file reaches the disk too (best effort: some file systems refuse). */
static void sync_dir_of(const char *path)
{
    char dir[4096];
    if (dir_of(path, dir, sizeof dir) != 0)
        return;
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        (void)fsync(fd);
        close(fd);
    }
}

/* stdout and stderr are the program's: flushed, never closed. */
static int borrowed(const FILE *f) { return f == stdout || f == stderr; }

int dp_atomic_commit(dp_atomic_file_t *a)
{
    int failed = fflush(a->f) != 0 || ferror(a->f);
    int saved = errno;
    if (a->direct) {
        if (!borrowed(a->f) && fclose(a->f) != 0 && !failed) {
            failed = 1;
            saved = errno;
        }
        a->f = NULL;
        errno = saved;
        return failed ? -1 : 0;
    }
    if (!failed && fsync(fileno(a->f)) != 0) {
        failed = 1;
        saved = errno;
    }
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
        unlink(a->tmp);
        errno = saved;
        return -1;
    }
    sync_dir_of(a->path);
    return 0;
}

void dp_atomic_abort(dp_atomic_file_t *a)
{
    if (a->f && !borrowed(a->f))
        fclose(a->f);
    else if (a->f)
        fflush(a->f);
    a->f = NULL;
    if (!a->direct && a->tmp[0])
        unlink(a->tmp);
}

/*
 * A temporary of ours whose process is gone: "<name>.tmp.<pid>" with a non-empty name and pid all digits,
 * a regular file (not a link, not a folder, one name only) owned by us, and no process pid alive.
 */
static int stale_temporary(int dfd, const char *name)
{
    const char *t = strstr(name, ".tmp.");
    if (!t || t == name)
        return 0;
    const char *p = t + 5;
    while (strstr(p, ".tmp.")) /* the last ".tmp." is the suffix */
        p = strstr(p, ".tmp.") + 5;
    if (*p < '1' || *p > '9')
        return 0;
    char *end = NULL;
    errno = 0;
    long pid = strtol(p, &end, 10);
    if (errno != 0 || *end != '\0' || pid <= 0 || pid > INT_MAX)
        return 0;
    struct stat st;
    if (fstatat(dfd, name, &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1 ||
        st.st_uid != geteuid())
        return 0;
    return kill((pid_t)pid, 0) != 0 && errno == ESRCH;
}

int dp_make_dirs(const char *dir, char *failed, size_t n)
{
    char path[4096];
    const size_t len = strlen(dir);
    if (len == 0 || len >= sizeof path) {
        errno = ENAMETOOLONG;
        return -1;
    }
    memcpy(path, dir, len + 1);
    for (size_t i = 1; i <= len; ++i)
        if (path[i] == '/' || path[i] == '\0') {
            const char c = path[i];
            path[i] = '\0';
            if (mkdir(path, 0777) != 0 && errno != EEXIST) {
                if (failed)
                    snprintf(failed, n, "%s", path);
                return -1;
            }
            path[i] = c;
        }
    return 0;
}

int dp_atomic_remove_stale(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    int dfd = dirfd(d), removed = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL)
        if (stale_temporary(dfd, e->d_name) && unlinkat(dfd, e->d_name, 0) == 0)
            ++removed;
    closedir(d);
    return removed;
}
