/* Output files: the one rule for every file the project writes (see docs/reliability.md, "Output files"). */
#ifndef DACPAINT_ATOMIC_FILE_H
#define DACPAINT_ATOMIC_FILE_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * What a name given as an output refers to decides how it is written:
 * - "-": standard output, written directly (where a program documents that it accepts "-");
 * - a new path or an existing regular file: written whole or not at all, through a temporary
 *   "<file>.tmp.<pid>" in the same folder, flushed, fsynced, then renamed over the file;
 * - a symlink (a chain of them): the same, applied to the file it finally points to; the link stays;
 * - anything else that exists (character or block device, FIFO, socket): opened and written
 *   directly, never renamed over, never removed (a FIFO waits for its reader, as a shell redirection does).
 *   A folder is refused (EISDIR), a path under a regular file fails (ENOTDIR);
 * - a name that reaches /proc (/dev/stdout, /dev/fd/N: a process's open file): written directly; when it is
 *   this program's stdout or stderr, through that stream (same buffer, same position, never closed);
 * - in /dev, no temporary and no new file is ever made: a new name there fails (EPERM), an existing
 *   regular file there is written directly.
 * No temporary is ever made beside anything but a regular file (or a new one) in its own folder.
 * Replacing a regular file keeps its permission bits; it does not keep extra hard links (a new inode).
 */
typedef struct {
    FILE *f;         /* write here */
    int direct;      /* 1: f is the target itself (stdout, device, FIFO): nothing to rename or remove */
    char tmp[4096];  /* the temporary's path (empty when direct) */
    char path[4096]; /* the final file: the name given, with symlinks resolved */
} dp_atomic_file_t;

/* Opens the output named path for writing, by the rule above. Returns 0, or -1 with errno set. */
int dp_atomic_open(dp_atomic_file_t *a, const char *path);
/*
 * Finishes the output: flushes (and for a regular file syncs and renames the temporary onto the
 * final file). On any failure the temporary is removed and the final file left as it was; -1, errno set.
 */
int dp_atomic_commit(dp_atomic_file_t *a);
/* Gives up: closes and removes the temporary (the final file is untouched; a direct target keeps what reached it). */
void dp_atomic_abort(dp_atomic_file_t *a);

/*
 * Removes from folder dir the temporaries left by killed processes: "<name>.tmp.<pid>" that are regular
 * files with one link, owned by this user, of a pid no process has. Nothing else is touched (not links,
 * folders, other users' files, nor a live process's temporaries). Returns how many it removed, -1 when
 * dir cannot be read.
 */
int dp_atomic_remove_stale(const char *dir);

/*
 * mkdir -p: makes dir and every missing folder above it (mode 0777 less the umask; one that exists is
 * fine). Returns 0, or -1 with errno (ENAMETOOLONG for an empty name or one of 4096 bytes or more) and,
 * when failed is not NULL, the prefix of dir that could not be made in failed (n bytes).
 */
int dp_make_dirs(const char *dir, char *failed, size_t n);

#ifdef __cplusplus
}
#endif

#endif
