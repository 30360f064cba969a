/* Sizes for the cross report, from each target's own compile: every array's size (nm -S) is the quantity named. */
#include <stdint.h>

#include "dacpaint/ctrl.h"
#include "dacpaint/reactive.h"

/* The controller's state for the default config: dp_ctrl_t, 50 bases of 20 B, rings of 15 x (1 + 4) B. */
const uint8_t dp_fw_size_state[sizeof(dp_ctrl_t) + 50u * sizeof(dp_cereb_basis_t) +
                               15u * (sizeof(uint8_t) + sizeof(int32_t))] = {0};
const uint8_t dp_fw_size_ctrl[sizeof(dp_ctrl_t)] = {0};
const uint8_t dp_fw_size_basis[sizeof(dp_cereb_basis_t)] = {0};
