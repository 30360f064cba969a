/* Host tool: writes the cerebellum the deployment images load (the golden stream, saved) to a file. */
#include <stdio.h>

#include "support/golden.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: golden_save OUTPUT.bin\n");
        return 2;
    }
    static uint8_t buf[DP_GOLDEN_SAVE_BYTES];
    if (dp_golden_ctrl_save(DP_GOLDEN_SAVE_ITERATIONS, buf, sizeof buf) != sizeof buf) {
        fprintf(stderr, "golden_save: the saved state is not DP_GOLDEN_SAVE_BYTES long\n");
        return 1;
    }
    FILE *f = fopen(argv[1], "wb");
    if (!f) {
        fprintf(stderr, "golden_save: cannot create %s\n", argv[1]);
        return 1;
    }
    int ok = fwrite(buf, 1, sizeof buf, f) == sizeof buf;
    if (fclose(f) != 0 || !ok) {
        fprintf(stderr, "golden_save: cannot write %s\n", argv[1]);
        remove(argv[1]);
        return 1;
    }
    return 0;
}
