/* Deployment firmware: loads a saved cerebellum linked in as a const array (weights_to_c), then runs the golden stream. */
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "fw_util.h"
#include "support/golden.h"

/* Defined by the C source weights_to_c generated from a dp_cereb_save file. */
extern const uint8_t dp_fw_weights[];
extern const size_t dp_fw_weights_size;

int main(void)
{
    /* The image's own hash, so that the host can tell these are the bytes it saved. */
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < dp_fw_weights_size; ++i)
        h = (h ^ dp_fw_weights[i]) * 16777619u;
    dp_fw_print_hex("DPHASH image", h);
    uint32_t hash;
    dp_status_t st = dp_golden_ctrl_hash_loaded(dp_fw_weights, dp_fw_weights_size, DP_GOLDEN_CTRL_ITERATIONS, &hash);
    if (st != DP_OK) {
        dp_fw_print_dec("DPLOAD failed, status", (uint32_t)st);
        return 1;
    }
    dp_fw_print_hex("DPHASH load", hash);
    dp_fw_write("DPDONE\n");
    return 0;
}
