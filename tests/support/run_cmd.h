/* What the tests do with programs and files as a user would: run a command, compare outputs. */
#ifndef DP_TEST_RUN_CMD_H
#define DP_TEST_RUN_CMD_H

#include <stddef.h>

/*
 * Runs cmd through /bin/sh with stdout to /dev/null (unless cmd redirects it) and stderr to a
 * temporary file; returns the exit status (-1 when killed by a signal) and copies the first
 * stderr line (with its newline) into line. Also counts stderr lines into *n_lines when given.
 */
int dp_test_sh(const char *cmd, char *line, size_t n, int *n_lines);

/* 1 when both files exist and hold the same bytes. */
int dp_test_files_equal(const char *a, const char *b);

/* The folder of the programs under test: $DP_BIN, else build/bin. */
const char *dp_test_bin(void);

#endif
