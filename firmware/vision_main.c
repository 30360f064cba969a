/* Perception firmware: the golden stream of camera frames through dp_vision_step, its hash and memory over semihosting.
 */
#include "board.h"
#include "fw_util.h"
#include "support/golden_vision.h"

/* The frame and the work memory live in .bss: the RAM a board needs for them (make cross prints it). */
static uint8_t frame[DP_VISION_MAX_W * DP_VISION_MAX_H];
static dp_vision_work_t work;

#ifdef DP_BENCH_FRAMES
/* The bench: one frame made once, then perceived DP_BENCH_FRAMES times (two lengths subtracted: one frame's cost). */
static dp_vision_t vis;
int main(void)
{
    dp_golden_vision_frame(4, frame);
    if (dp_vision_init(&vis, &dp_golden_vision_config) != DP_OK)
        return 1;
    dp_vision_out_t o;
    uint32_t acc = 0;
    for (int i = 0; i < DP_BENCH_FRAMES; ++i) {
        dp_vision_step(&vis, frame, &work, &o);
        acc += (uint32_t)o.d_q24;
    }
    dp_fw_print_hex("DPBENCH vision", acc);
    dp_fw_write("DPDONE\n");
    return 0;
}
#else
int main(void)
{
    dp_fw_print_hex("DPHASH vision", dp_golden_vision_hash(frame, &work));
    dp_fw_print_dec("DPINFO vision_frame_bytes", (uint32_t)sizeof frame);
    dp_fw_print_dec("DPINFO vision_work_bytes", (uint32_t)sizeof work);
    dp_fw_print_dec("DPINFO vision_state_bytes", (uint32_t)sizeof(dp_vision_t));
    dp_fw_write("DPDONE\n");
    return 0;
}
#endif
