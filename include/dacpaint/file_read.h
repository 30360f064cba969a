/* Reading a whole input file with a bound: the one reader of configs, sweep specs, saved states and CSVs. */
#ifndef DACPAINT_FILE_READ_H
#define DACPAINT_FILE_READ_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Reads all of path into a new heap buffer, NUL-terminated after its *len bytes (the caller frees it).
 * NULL with errno: the open or read error, ENOMEM, or EFBIG when the file holds more than max bytes
 * (a device such as /dev/zero is refused after max + 1 bytes, not read until memory runs out).
 */
char *dp_file_read_all(const char *path, size_t max, size_t *len);

#ifdef __cplusplus
}
#endif

#endif
