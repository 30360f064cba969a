/* The benchmarks' wall clock: monotonic seconds as a double. */
#ifndef DP_BENCH_CLOCK_H
#define DP_BENCH_CLOCK_H

#include <time.h>

static inline double dp_bench_now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

#endif
