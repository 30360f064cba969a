/* Golden-vector firmware: runs the core's golden streams and prints their hashes over semihosting. */
#include "board.h"
#include "fw_util.h"
#include "support/golden.h"
#include "support/golden_context.h"
#include "support/golden_skin.h"

static dp_golden_ctrl_box_t probe_box;

int main(void)
{
    dp_fw_print_hex("DPHASH cereb", dp_golden_cereb_hash(DP_GOLDEN_ITERATIONS));
    dp_fw_print_hex("DPHASH edge", dp_golden_edge_hash());
    dp_fw_print_hex("DPHASH ctrl", dp_golden_ctrl_hash(DP_GOLDEN_CTRL_ITERATIONS));
    dp_fw_print_hex("DPHASH context", dp_golden_context_hash(DP_GOLDEN_CONTEXT_ITERATIONS));
    dp_fw_print_hex("DPHASH skin", dp_golden_skin_hash(DP_GOLDEN_SKIN_FRAMES));
    /* The same stream again with every step probed: its hash must not change, and the deepest stack is kept. */
    if (dp_golden_ctrl_init(&probe_box) != DP_OK)
        return 1;
    dp_fw_print_hex("DPHASH ctrl_probed",
                    dp_golden_ctrl_run(&probe_box, DP_GOLDEN_CTRL_ITERATIONS, dp_fw_probed_ctrl_step));
    dp_fw_print_dec("DPINFO step_stack_bytes", dp_fw_probe_max_bytes);
    dp_fw_print_dec("DPINFO probe_overflow", (uint32_t)dp_fw_probe_overflow);
    dp_fw_print_dec("DPINFO state_bytes", (uint32_t)sizeof probe_box);
    dp_fw_write("DPDONE\n");
    return 0;
}
