/*
 * CUnit suite of src/util: the one rule for output files (atomic_file.h) on every kind of name it can get
 * (new, regular, symlinks, FIFO, character device, "-", a process's open file, folders), the removal of
 * stale temporaries, and paint_sim --save-weights on the same kinds. Everything lives in the suite's own
 * temporary folder (support/tmpdir.h); no system path is named as an output, but /dev/null when not root
 * (a device of the test's own needs root; a non-root process cannot replace /dev/null: test_char_device).
 */
#define _GNU_SOURCE /* makedev */
#include "dacpaint/atomic_file.h"

#include "dacpaint/file_read.h"
#include "support/cu_run.h"
#include "support/run_cmd.h"
#include "support/skip.h"
#include "support/tmpdir.h"

#include <CUnit/CUnit.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#define PATHN 1400

/* A fresh folder of the suite's for one test, so that "nothing left behind" can be counted. */
static char *fresh_dir(char *out, const char *name)
{
    return dp_test_tmpsub(out, PATHN, name);
}

static char *in_dir(char *out, const char *dir, const char *name)
{
    if (snprintf(out, PATHN, "%s/%s", dir, name) >= PATHN)
        abort(); /* the suite's folder is short (tmpdir.h): never a truncated name */
    return out;
}

/* Entries of dir (without . and ..) whose name contains ".tmp."; the count of all entries in *all. */
static int temporaries_in(const char *dir, int *all)
{
    DIR *d = opendir(dir);
    int n = 0, every = 0;
    if (!d)
        return -1;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        ++every;
        n += strstr(e->d_name, ".tmp.") != NULL;
    }
    closedir(d);
    if (all)
        *all = every;
    return n;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    CU_ASSERT_PTR_NOT_NULL_FATAL(f);
    fputs(text, f);
    fclose(f);
}

/* The whole of a file into buf (NUL-terminated); its length, or -1. */
static long read_all(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    size_t n = fread(buf, 1, cap - 1, f);
    buf[n] = '\0';
    fclose(f);
    return (long)n;
}

/* dp_atomic_open + text + commit; the commit's result (-1 also when the open fails), errno kept. */
static int put(const char *path, const char *text)
{
    dp_atomic_file_t a;
    if (dp_atomic_open(&a, path) != 0)
        return -1;
    fputs(text, a.f);
    return dp_atomic_commit(&a);
}

static mode_t kind(const char *path)
{
    struct stat st;
    return lstat(path, &st) == 0 ? (st.st_mode & S_IFMT) : 0;
}

/* A pid that no process has: a child's, after it was reaped. */
static long dead_pid(void)
{
    pid_t p = fork();
    if (p == 0)
        _exit(0);
    waitpid(p, NULL, 0);
    return (long)p;
}

static void test_new_and_regular(void)
{
    char dir[PATHN], f[PATHN], buf[256];
    fresh_dir(dir, "regular");
    in_dir(f, dir, "out.txt");
    CU_ASSERT_EQUAL(put(f, "first\n"), 0);
    CU_ASSERT_EQUAL(read_all(f, buf, sizeof buf), 6);
    CU_ASSERT_STRING_EQUAL(buf, "first\n");
    /* Replacing a file: new bytes, its permissions kept, no temporary beside it. */
    CU_ASSERT_EQUAL_FATAL(chmod(f, 0640), 0);
    CU_ASSERT_EQUAL(put(f, "second\n"), 0);
    CU_ASSERT_EQUAL(read_all(f, buf, sizeof buf), 7);
    CU_ASSERT_STRING_EQUAL(buf, "second\n");
    struct stat st;
    CU_ASSERT_EQUAL_FATAL(stat(f, &st), 0);
    CU_ASSERT_EQUAL(st.st_mode & 07777, 0640);
    int all = 0;
    CU_ASSERT_EQUAL(temporaries_in(dir, &all), 0);
    CU_ASSERT_EQUAL(all, 1);
}

/* Whole or not at all: a write that fails (file size limit) or is given up leaves the old file as it was. */
static void test_failure_keeps_old_file(void)
{
    char dir[PATHN], f[PATHN], buf[256];
    fresh_dir(dir, "failure");
    in_dir(f, dir, "keep.txt");
    write_text(f, "old contents\n");

    dp_atomic_file_t a;
    CU_ASSERT_EQUAL_FATAL(dp_atomic_open(&a, f), 0);
    fputs("half of a new", a.f);
    dp_atomic_abort(&a);
    CU_ASSERT_EQUAL(read_all(f, buf, sizeof buf), 13);
    CU_ASSERT_STRING_EQUAL(buf, "old contents\n");
    CU_ASSERT_EQUAL(temporaries_in(dir, NULL), 0);

    /* A real write error: RLIMIT_FSIZE makes the flush fail with EFBIG (as a full disk would fail it). */
    struct rlimit old;
    CU_ASSERT_EQUAL_FATAL(getrlimit(RLIMIT_FSIZE, &old), 0);
    void (*prev)(int) = signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = old;
    small.rlim_cur = 1024;
    CU_ASSERT_EQUAL_FATAL(setrlimit(RLIMIT_FSIZE, &small), 0);
    CU_ASSERT_EQUAL_FATAL(dp_atomic_open(&a, f), 0);
    for (int i = 0; i < 4096; ++i)
        fputc('x', a.f);
    int rc = dp_atomic_commit(&a);
    int err = errno;
    setrlimit(RLIMIT_FSIZE, &old);
    signal(SIGXFSZ, prev);
    CU_ASSERT_EQUAL(rc, -1);
    CU_ASSERT_EQUAL(err, EFBIG);
    CU_ASSERT_EQUAL(read_all(f, buf, sizeof buf), 13);
    CU_ASSERT_STRING_EQUAL(buf, "old contents\n");
    int all = 0;
    CU_ASSERT_EQUAL(temporaries_in(dir, &all), 0);
    CU_ASSERT_EQUAL(all, 1);
}

static void test_symlinks(void)
{
    char dir[PATHN], target[PATHN], link1[PATHN], link2[PATHN], dang[PATHN], loop[PATHN], buf[256], text[PATHN];
    fresh_dir(dir, "links");
    in_dir(target, dir, "target.txt");
    in_dir(link1, dir, "link1");
    in_dir(link2, dir, "link2");
    write_text(target, "before\n");
    CU_ASSERT_EQUAL_FATAL(symlink("target.txt", link1), 0); /* relative */
    CU_ASSERT_EQUAL_FATAL(symlink(link1, link2), 0);        /* absolute, to a link: a chain */

    CU_ASSERT_EQUAL(put(link1, "through one link\n"), 0);
    CU_ASSERT_EQUAL(kind(link1), S_IFLNK);
    CU_ASSERT(readlink(link1, text, sizeof text) == 10 && memcmp(text, "target.txt", 10) == 0);
    CU_ASSERT_EQUAL(read_all(target, buf, sizeof buf), 17);
    CU_ASSERT_STRING_EQUAL(buf, "through one link\n");

    CU_ASSERT_EQUAL(put(link2, "through a chain\n"), 0);
    CU_ASSERT_EQUAL(kind(link2), S_IFLNK);
    CU_ASSERT_EQUAL(kind(link1), S_IFLNK);
    CU_ASSERT_EQUAL(kind(target), S_IFREG);
    CU_ASSERT_EQUAL(read_all(target, buf, sizeof buf), 16);
    CU_ASSERT_STRING_EQUAL(buf, "through a chain\n");

    /* A dangling link: the file it names is created, the link stays. */
    in_dir(dang, dir, "dangling");
    CU_ASSERT_EQUAL_FATAL(symlink("made_by_link.txt", dang), 0);
    CU_ASSERT_EQUAL(put(dang, "new\n"), 0);
    CU_ASSERT_EQUAL(kind(dang), S_IFLNK);
    char made[PATHN];
    CU_ASSERT_EQUAL(read_all(in_dir(made, dir, "made_by_link.txt"), buf, sizeof buf), 4);

    /* A loop: ELOOP, nothing made. */
    in_dir(loop, dir, "loop");
    CU_ASSERT_EQUAL_FATAL(symlink("loop", loop), 0);
    errno = 0;
    CU_ASSERT_EQUAL(put(loop, "x"), -1);
    CU_ASSERT_EQUAL(errno, ELOOP);
    int all = 0;
    CU_ASSERT_EQUAL(temporaries_in(dir, &all), 0);
    CU_ASSERT_EQUAL(all, 6); /* target, link1, link2, dangling, made_by_link.txt, loop */
}

/* A FIFO with a reader: the reader gets exactly the bytes, the FIFO is still a FIFO. */
static void test_fifo(void)
{
    char dir[PATHN], fifo[PATHN], got[PATHN], buf[70000];
    fresh_dir(dir, "fifo");
    in_dir(fifo, dir, "fifo");
    in_dir(got, dir, "got");
    CU_ASSERT_EQUAL_FATAL(mkfifo(fifo, 0600), 0);
    pid_t reader = fork();
    CU_ASSERT_FATAL(reader >= 0);
    if (reader == 0) { /* cat fifo > got */
        int in = open(fifo, O_RDONLY), out = open(got, O_WRONLY | O_CREAT | O_TRUNC, 0600);
        char b[4096];
        ssize_t n;
        while (in >= 0 && out >= 0 && (n = read(in, b, sizeof b)) > 0)
            if (write(out, b, (size_t)n) != n)
                _exit(1);
        _exit(in >= 0 && out >= 0 ? 0 : 1);
    }
    /* More than a pipe's 64 KiB buffer, so that the writer really waits for the reader. */
    dp_atomic_file_t a;
    CU_ASSERT_EQUAL_FATAL(dp_atomic_open(&a, fifo), 0);
    CU_ASSERT(a.direct);
    for (int i = 0; i < 69999; ++i)
        fputc('a' + i % 26, a.f);
    CU_ASSERT_EQUAL(dp_atomic_commit(&a), 0);
    int st = 0;
    waitpid(reader, &st, 0);
    CU_ASSERT(WIFEXITED(st) && WEXITSTATUS(st) == 0);
    CU_ASSERT_EQUAL_FATAL(read_all(got, buf, sizeof buf), 69999);
    int bad = 0;
    for (int i = 0; i < 69999; ++i)
        bad += buf[i] != 'a' + i % 26;
    CU_ASSERT_EQUAL(bad, 0);
    CU_ASSERT_EQUAL(kind(fifo), S_IFIFO);
    CU_ASSERT_EQUAL(temporaries_in(dir, NULL), 0);
}

/* The machine's /dev/null, 1:3, written through as a process that may not write /dev (never root): still 1:3. */
static void check_dev_null_written_through(void)
{
    CU_ASSERT_FATAL(geteuid() != 0); /* only where a wrong rename over the device would fail, not replace it */
    CU_ASSERT_EQUAL(put("/dev/null", "into the null device\n"), 0);
    struct stat st;
    CU_ASSERT_EQUAL_FATAL(lstat("/dev/null", &st), 0);
    CU_ASSERT(S_ISCHR(st.st_mode) && major(st.st_rdev) == 1u && minor(st.st_rdev) == 3u);
}

/*
 * A character device the test makes itself (a copy of /dev/null's numbers, 1:3, inside its folder), written
 * through: still a character device with the same numbers afterwards, no temporary beside it. Making one needs
 * root (CAP_MKNOD). Not root, the case runs on /dev/null itself, which such a process cannot replace (it may
 * not write /dev: a rename over it fails, so the write-through is still what is tested and the machine is
 * safe); as root without CAP_MKNOD (a container) the case cannot run: a skip (support/skip.h).
 */
static void test_char_device(void)
{
    char dir[PATHN], dev[PATHN];
    fresh_dir(dir, "device");
    in_dir(dev, dir, "null_copy");
    if (mknod(dev, S_IFCHR | 0666, makedev(1, 3)) != 0) {
        int e = errno;
        if (geteuid() != 0) {
            check_dev_null_written_through();
            return;
        }
        CU_ASSERT_EQUAL(e, EPERM); /* as root only a container's missing CAP_MKNOD excuses it */
        dp_test_skip("mknod 1:3 refused as root (%s): character device case not run", strerror(e));
        return;
    }
    CU_ASSERT_EQUAL(put(dev, "into the null device\n"), 0);
    struct stat st;
    CU_ASSERT_EQUAL_FATAL(lstat(dev, &st), 0);
    CU_ASSERT(S_ISCHR(st.st_mode));
    CU_ASSERT_EQUAL(major(st.st_rdev), 1u);
    CU_ASSERT_EQUAL(minor(st.st_rdev), 3u);
    /* Through a symlink to it too. */
    char link[PATHN];
    CU_ASSERT_EQUAL_FATAL(symlink(dev, in_dir(link, dir, "to_null")), 0);
    CU_ASSERT_EQUAL(put(link, "again\n"), 0);
    CU_ASSERT_EQUAL(kind(link), S_IFLNK);
    CU_ASSERT_EQUAL(kind(dev), S_IFCHR);
    int all = 0;
    CU_ASSERT_EQUAL(temporaries_in(dir, &all), 0);
    CU_ASSERT_EQUAL(all, 2);
}

/*
 * In a child whose stdout is a pipe (or the file fd_file, opened to append), writes text to name; the parent
 * gets what the pipe carried into out. Returns the child's status.
 */
static int child_writes(const char *name, const char *text, const char *fd_file, char *out, size_t cap)
{
    int p[2];
    if (pipe(p) != 0)
        return -1;
    pid_t c = fork();
    if (c == 0) {
        close(p[0]);
        int fd = fd_file ? open(fd_file, O_WRONLY | O_APPEND) : p[1];
        if (fd < 0 || dup2(fd, STDOUT_FILENO) < 0)
            _exit(3);
        fputs("[stdout before]", stdout); /* buffered in stdout: the output must come after it */
        _exit(put(name, text) == 0 && fflush(stdout) == 0 ? 0 : 4);
    }
    close(p[1]);
    size_t n = 0;
    ssize_t r;
    while (n + 1 < cap && (r = read(p[0], out + n, cap - 1 - n)) > 0)
        n += (size_t)r;
    out[n] = '\0';
    close(p[0]);
    int st = 0;
    waitpid(c, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* "-" is standard output; a link to /proc/self/fd/1 (what /dev/stdout is) is written there too, never renamed. */
static void test_stdout(void)
{
    char dir[PATHN], buf[512], link[PATHN], file[PATHN];
    fresh_dir(dir, "stdout");
    CU_ASSERT_EQUAL(child_writes("-", "weights\n", NULL, buf, sizeof buf), 0);
    CU_ASSERT_STRING_EQUAL(buf, "[stdout before]weights\n");

    in_dir(link, dir, "my_stdout");
    CU_ASSERT_EQUAL_FATAL(symlink("/proc/self/fd/1", link), 0);
    CU_ASSERT_EQUAL(child_writes(link, "to a pipe\n", NULL, buf, sizeof buf), 0);
    CU_ASSERT_STRING_EQUAL(buf, "[stdout before]to a pipe\n");
    CU_ASSERT_EQUAL(kind(link), S_IFLNK);

    /* stdout appending to a regular file ("prog >> log"): the log keeps its head, gets the bytes in order. */
    in_dir(file, dir, "log");
    write_text(file, "head\n");
    CU_ASSERT_EQUAL(child_writes(link, "body\n", file, buf, sizeof buf), 0);
    CU_ASSERT_EQUAL(read_all(file, buf, sizeof buf), 25);
    CU_ASSERT_STRING_EQUAL(buf, "head\n[stdout before]body\n");
    int all = 0;
    CU_ASSERT_EQUAL(temporaries_in(dir, &all), 0);
    CU_ASSERT_EQUAL(all, 2);
}

/*
 * In dir, "read_only" (0555) refuses a new file with EACCES and "writable" (0777) takes one:
 * the refusal comes from the folder's permission, not from the path. Permissions do not stop root, so as root the
 * case runs in a child that dropped to the user "nobody" (65534 when there is none), with the suite's folders
 * made traversable for the time of the case. 0 when it held, 1 when not, 2 when no user could be dropped to.
 */
static int read_only_case(const char *dir)
{
    char ro_x[PATHN], rw_x[PATHN];
    in_dir(ro_x, dir, "read_only/x");
    in_dir(rw_x, dir, "writable/x");
    const int root = geteuid() == 0;
    struct stat top, sub;
    if (root && (stat(dp_test_tmpdir(), &top) != 0 || stat(dir, &sub) != 0 || chmod(dp_test_tmpdir(), 0711) != 0 ||
                 chmod(dir, 0711) != 0))
        return 1;
    pid_t c = fork();
    if (c == 0) {
        if (root) {
            const struct passwd *pw = getpwnam("nobody");
            uid_t uid = pw ? pw->pw_uid : 65534;
            gid_t gid = pw ? pw->pw_gid : 65534;
            if (setgroups(0, NULL) != 0 || setgid(gid) != 0 || setuid(uid) != 0 || geteuid() == 0)
                _exit(2);
        }
        errno = 0;
        if (put(ro_x, "x") != -1 || errno != EACCES)
            _exit(1);
        _exit(put(rw_x, "x") == 0 && kind(rw_x) == S_IFREG ? 0 : 1);
    }
    int status = 0;
    int waited = c > 0 && waitpid(c, &status, 0) == c;
    if (root) {
        chmod(dir, sub.st_mode & 07777);
        chmod(dp_test_tmpdir(), top.st_mode & 07777);
    }
    remove(rw_x);
    return waited && WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

/*
 * Names that cannot be written: a clear errno, nothing made. As root, permissions stop nothing, so the
 * cases are ones that fail for root too: a folder (EISDIR), a path under a regular file (ENOTDIR), a
 * missing folder (ENOENT), an empty name; and a folder without write permission, as another user when root.
 */
static void test_unwritable(void)
{
    char dir[PATHN], sub[PATHN], plain[PATHN], under[PATHN], missing[PATHN];
    fresh_dir(dir, "unwritable");
    in_dir(sub, dir, "a_folder");
    CU_ASSERT_EQUAL_FATAL(mkdir(sub, 0700), 0);
    errno = 0;
    CU_ASSERT_EQUAL(put(sub, "x"), -1);
    CU_ASSERT_EQUAL(errno, EISDIR);
    in_dir(plain, dir, "plain");
    write_text(plain, "p");
    in_dir(under, plain, "x");
    errno = 0;
    CU_ASSERT_EQUAL(put(under, "x"), -1);
    CU_ASSERT_EQUAL(errno, ENOTDIR);
    in_dir(missing, dir, "no/such/folder/x");
    errno = 0;
    CU_ASSERT_EQUAL(put(missing, "x"), -1);
    CU_ASSERT_EQUAL(errno, ENOENT);
    errno = 0;
    CU_ASSERT_EQUAL(put("", "x"), -1);
    CU_ASSERT_EQUAL(errno, ENOENT);
    char ro[PATHN], rw[PATHN];
    in_dir(ro, dir, "read_only");
    in_dir(rw, dir, "writable");
    CU_ASSERT_EQUAL_FATAL(mkdir(ro, 0555), 0);
    CU_ASSERT_EQUAL_FATAL(mkdir(rw, 0777), 0);
    CU_ASSERT_EQUAL_FATAL(chmod(rw, 0777), 0); /* whatever the umask */
    int st = read_only_case(dir);
    chmod(ro, 0700);
    if (st == 2)
        dp_test_skip("as root, no user to drop to (setuid refused): the read-only-folder case not run");
    else
        CU_ASSERT_EQUAL(st, 0);
    int all = 0;
    CU_ASSERT_EQUAL(temporaries_in(dir, &all), 0);
    CU_ASSERT_EQUAL(all, 4);
    CU_ASSERT_EQUAL(kind(sub), S_IFDIR);
}

/* Only our own temporaries of dead processes go: regular, one link, ours, "<name>.tmp.<pid>". */
static void test_remove_stale(void)
{
    char dir[PATHN], p[PATHN], name[128];
    fresh_dir(dir, "stale");
    long dead = dead_pid(), live = (long)getpid();
    snprintf(name, sizeof name, "summary.csv.tmp.%ld", dead);
    write_text(in_dir(p, dir, name), "stale"); /* the only one to go */
    snprintf(name, sizeof name, "summary.csv.tmp.%ld", live);
    write_text(in_dir(p, dir, name), "a live process's");
    snprintf(name, sizeof name, "link.tmp.%ld", dead);
    CU_ASSERT_EQUAL_FATAL(symlink("summary.csv", in_dir(p, dir, name)), 0);
    snprintf(name, sizeof name, "folder.tmp.%ld", dead);
    CU_ASSERT_EQUAL_FATAL(mkdir(in_dir(p, dir, name), 0700), 0);
    snprintf(name, sizeof name, "hard.tmp.%ld", dead);
    write_text(in_dir(p, dir, name), "two names");
    char other[PATHN];
    CU_ASSERT_EQUAL_FATAL(link(p, in_dir(other, dir, "hard_other_name")), 0);
    snprintf(name, sizeof name, ".tmp.%ld", dead);
    write_text(in_dir(p, dir, name), "no name before the suffix");
    snprintf(name, sizeof name, "x.tmp.%ldz", dead);
    write_text(in_dir(p, dir, name), "not a pid");
    write_text(in_dir(p, dir, "x.tmp.0"), "pid 0");
    write_text(in_dir(p, dir, "x.tmp.-5"), "negative");
    write_text(in_dir(p, dir, "user.tmp"), "user file");
    int before = 0, after = 0;
    temporaries_in(dir, &before);
    CU_ASSERT_EQUAL(dp_atomic_remove_stale(dir), 1);
    temporaries_in(dir, &after);
    CU_ASSERT_EQUAL(after, before - 1);
    snprintf(name, sizeof name, "summary.csv.tmp.%ld", dead);
    CU_ASSERT_NOT_EQUAL(access(in_dir(p, dir, name), F_OK), 0);
    CU_ASSERT_EQUAL(dp_atomic_remove_stale(p), -1); /* not a folder */
}

/* ---- paint_sim --save-weights, as a user gives it ---- */

static const char *SIM = "--quiet --no-render --runs 1 --iterations 60 --condition adaptive";

static int paint_sim(const char *out_dir, const char *weights, const char *redirect, char *line)
{
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s/paint_sim %s --out %s --save-weights %s %s", dp_test_bin(), SIM, out_dir, weights,
             redirect);
    return dp_test_sh(cmd, line, 512, NULL);
}

/* The one bounded reader: exactly max bytes is read, one more is EFBIG, an endless device is refused. */
static void test_file_read_all(void)
{
    char path[512];
    dp_test_tmppath(path, sizeof path, "read_all.txt");
    FILE *f = fopen(path, "wb");
    CU_ASSERT_FATAL(f != NULL);
    for (int i = 0; i < 20000; ++i)
        fputc('a' + i % 26, f);
    fclose(f);
    size_t len = 0;
    char *b = dp_file_read_all(path, 20000, &len);
    CU_ASSERT_FATAL(b != NULL);
    CU_ASSERT_EQUAL(len, 20000);
    CU_ASSERT_EQUAL(b[19999], 'a' + 19999 % 26);
    CU_ASSERT_EQUAL(b[20000], '\0');
    free(b);
    errno = 0;
    CU_ASSERT_PTR_NULL(dp_file_read_all(path, 19999, &len));
    CU_ASSERT_EQUAL(errno, EFBIG);
    f = fopen(path, "wb");
    CU_ASSERT_FATAL(f != NULL);
    fclose(f);
    b = dp_file_read_all(path, 10, &len);
    CU_ASSERT(b != NULL && len == 0 && b[0] == '\0');
    free(b);
    errno = 0;
    CU_ASSERT_PTR_NULL(dp_file_read_all("/dev/zero", 1 << 20, &len)); /* read, never written */
    CU_ASSERT_EQUAL(errno, EFBIG);
    dp_test_tmppath(path, sizeof path, "absent.txt");
    errno = 0;
    CU_ASSERT_PTR_NULL(dp_file_read_all(path, 10, &len));
    CU_ASSERT_EQUAL(errno, ENOENT);
}

static void test_paint_sim_save_weights(void)
{
    char dir[PATHN], ref[PATHN], out[PATHN], line[512], target[PATHN], link[PATHN], fifo[PATHN], got[PATHN];
    char cmd[8192], redirect[PATHN + 8];
    fresh_dir(dir, "paint_sim");
    in_dir(out, dir, "results");
    /* A plain file first: the reference bytes. */
    CU_ASSERT_EQUAL_FATAL(paint_sim(out, in_dir(ref, dir, "ref.bin"), "", line), 0);
    struct stat st;
    CU_ASSERT_FATAL(stat(ref, &st) == 0 && st.st_size > 0);

    /* A symlink: the target holds the bytes, the link stays. */
    in_dir(target, dir, "target.bin");
    in_dir(link, dir, "link.bin");
    CU_ASSERT_EQUAL_FATAL(symlink("target.bin", link), 0);
    CU_ASSERT_EQUAL(paint_sim(out, link, "", line), 0);
    CU_ASSERT_EQUAL(kind(link), S_IFLNK);
    CU_ASSERT(dp_test_files_equal(target, ref));

    /* A FIFO with a reader (cat in the background of the same shell). */
    in_dir(fifo, dir, "fifo");
    in_dir(got, dir, "from_fifo.bin");
    CU_ASSERT_EQUAL_FATAL(mkfifo(fifo, 0600), 0);
    snprintf(cmd, sizeof cmd, "cat %s > %s & %s/paint_sim %s --out %s --save-weights %s; rc=$?; wait; exit $rc", fifo,
             got, dp_test_bin(), SIM, out, fifo);
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, NULL), 0);
    CU_ASSERT_EQUAL(kind(fifo), S_IFIFO);
    CU_ASSERT(dp_test_files_equal(got, ref));

    /* "-" into a pipe. */
    in_dir(got, dir, "from_pipe.bin");
    snprintf(redirect, sizeof redirect, "| cat > %s", got);
    CU_ASSERT_EQUAL(paint_sim(out, "-", redirect, line), 0);
    CU_ASSERT(dp_test_files_equal(got, ref));

    /* A character device of the test's own (root only). */
    char dev[PATHN];
    in_dir(dev, dir, "null_copy");
    if (mknod(dev, S_IFCHR | 0666, makedev(1, 3)) == 0) {
        CU_ASSERT_EQUAL(paint_sim(out, dev, "", line), 0);
        CU_ASSERT_EQUAL(kind(dev), S_IFCHR);
    } else if (geteuid() != 0) { /* /dev/null itself, as in test_char_device: a non-root process cannot replace it */
        CU_ASSERT_EQUAL(paint_sim(out, "/dev/null", "", line), 0);
        CU_ASSERT_EQUAL(kind("/dev/null"), S_IFCHR);
    } else {
        dp_test_skip("mknod refused as root (%s): the device case of paint_sim not run", strerror(errno));
    }

    /* A name that cannot be written (under a regular file: fails for root too): exit 1, one line, nothing left. */
    char under[PATHN + 8];
    snprintf(under, sizeof under, "%s/w.bin", ref);
    int n_lines = 0;
    snprintf(cmd, sizeof cmd, "%s/paint_sim %s --out %s --save-weights %s", dp_test_bin(), SIM, out, under);
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, &n_lines), 1);
    CU_ASSERT_EQUAL(n_lines, 1);
    CU_ASSERT(strstr(line, "paint_sim: ") == line && strstr(line, "Not a directory") != NULL);
    printf("\n    %s", line);
    CU_ASSERT(dp_test_files_equal(target, ref)); /* untouched */
    CU_ASSERT_EQUAL(temporaries_in(dir, NULL), 0);
    CU_ASSERT_EQUAL(temporaries_in(out, NULL), 0);

    /* Reading is bounded too: a --load-weights file past 16 MiB (sparse here) is refused, exit 2, not read whole. */
    char big[PATHN];
    int fd = open(in_dir(big, dir, "big.bin"), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    CU_ASSERT_FATAL(fd >= 0);
    CU_ASSERT_EQUAL(ftruncate(fd, (off_t)17 << 20), 0);
    close(fd);
    snprintf(cmd, sizeof cmd, "%s/paint_sim %s --out %s --load-weights %s", dp_test_bin(), SIM, out, big);
    CU_ASSERT_EQUAL(dp_test_sh(cmd, line, sizeof line, &n_lines), 2);
    CU_ASSERT(n_lines == 1 && strstr(line, "File too large") != NULL);
    printf("\n    %s", line);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("util: output files", NULL, NULL);
    CU_add_test(s, "new and regular files: whole, permissions kept, no temporary", test_new_and_regular);
    CU_add_test(s, "a failed or abandoned write leaves the old file intact", test_failure_keeps_old_file);
    CU_add_test(s, "symlinks: target written, link kept (chain, dangling, loop)", test_symlinks);
    CU_add_test(s, "FIFO with a reader: exact bytes, still a FIFO", test_fifo);
    CU_add_test(s, "character device made by the test: written through, still a device", test_char_device);
    CU_add_test(s, "'-' and a link to /proc/self/fd/1: standard output, in order", test_stdout);
    CU_add_test(s, "unwritable names: clear errno, nothing left", test_unwritable);
    CU_add_test(s, "stale temporaries: only ours, of dead processes", test_remove_stale);
    CU_add_test(s, "dp_file_read_all: the bound exact, EFBIG past it, /dev/zero refused", test_file_read_all);
    CU_add_test(s, "paint_sim --save-weights: link, FIFO, '-', device, unwritable", test_paint_sim_save_weights);
    return dp_cu_run();
}
