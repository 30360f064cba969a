/* Helpers the firmware images share: line output of labelled numbers, the assert hook, the stack probe. */
#ifndef DP_FW_UTIL_H
#define DP_FW_UTIL_H

#include <stdint.h>

#include "dacpaint/ctrl.h"
#include "dacpaint/reactive.h"

/* Prints "<label> 0x<8 hex digits>\n". */
void dp_fw_print_hex(const char *label, uint32_t v);
/* Prints "<label> <decimal>\n". */
void dp_fw_print_dec(const char *label, uint32_t v);

/*
 * dp_ctrl_step with a stack high-water probe: paints the DP_FW_PROBE_BYTES
 * below the caller's stack pointer, steps, and finds the deepest word
 * overwritten. dp_fw_probe_max_bytes keeps the largest depth seen;
 * dp_fw_probe_overflow is set if the step reached the bottom of the
 * painted region (the figure is then only a lower bound).
 */
#define DP_FW_PROBE_BYTES 1024u
void dp_fw_probed_ctrl_step(dp_ctrl_t *c, const dp_ctrl_in_t *in, dp_ctrl_out_t *out);
extern uint32_t dp_fw_probe_max_bytes;
extern int dp_fw_probe_overflow;

#endif
