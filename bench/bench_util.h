/* What the benchmarks share: the wall clock, and the --steps N option of the instruction counts. */
#ifndef DP_BENCH_UTIL_H
#define DP_BENCH_UTIL_H

#include <stdlib.h>
#include <string.h>
#include <time.h>

static inline double dp_bench_now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/*
 * `--steps N` runs N steps quietly for callgrind (scripts/bench.sh): returns N, or 0 when the
 * option is absent (the program then times its default number of steps).
 */
static inline long dp_bench_steps_option(int argc, char **argv)
{
    return argc == 3 && strcmp(argv[1], "--steps") == 0 ? strtol(argv[2], NULL, 10) : 0;
}

#endif
