/* Host tool: writes the deployment test's saved cerebellum (the golden stream after DP_GOLDEN_SAVE_ITERATIONS) to a file. */
#include <stdio.h>

#include "support/golden.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: golden_save OUTPUT.bin\n");
        return 2;
    }
    static uint8_t buf[DP_GOLDEN_SAVE_BYTES];
    size_t n = dp_golden_ctrl_save(DP_GOLDEN_SAVE_ITERATIONS, buf, sizeof buf);
    FILE *f = fopen(argv[1], "wb");
    if (n != sizeof buf || !f || fwrite(buf, 1, n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "golden_save: cannot write %s\n", argv[1]);
        return 1;
    }
    return 0;
}
