/* Deployment firmware: loads a saved cerebellum linked in as a const array, then runs the golden stream. */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "fw_util.h"
#include "support/golden.h"

/* Defined by the C source weights_to_c generated from a dp_cereb_save file. */
extern const uint8_t dp_fw_weights[];
extern const size_t dp_fw_weights_size;
extern const dp_cereb_config_t dp_fw_weights_config;

int main(void)
{
    /* The image's own hash, so that the host can tell these are the bytes it saved. */
    uint32_t h = 2166136261u;
    for (size_t i = 0; i < dp_fw_weights_size; ++i)
        h = (h ^ dp_fw_weights[i]) * 16777619u;
    dp_fw_print_hex("DPHASH image", h);
    /* The config the image was saved with is the one the golden stream initialises the cerebellum with. */
    dp_fw_print_dec("DPINFO config_matches",
                    memcmp(&dp_fw_weights_config, &dp_golden_cereb_config, sizeof dp_golden_cereb_config) == 0);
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
