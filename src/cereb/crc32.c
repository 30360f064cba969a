/* The project's one CRC-32: the saved images (cereb_save.c, context_save.c) and the link's frames (src/link) check with it. */
#include "dacpaint/crc32.h"

/*
 * Four bits at a time through a 16-entry table (64 bytes of flash, no RAM): entry i is the CRC register after
 * shifting the nibble i through the reflected polynomial four times. About 5x fewer instructions than bit by bit
 * (the link checks two frames per control period), and the same values.
 */
static const uint32_t crc_nibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
    0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu,
};

uint32_t dp_crc32(const uint8_t *p, size_t n)
{
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        crc = (crc >> 4) ^ crc_nibble[crc & 0xFu];
        crc = (crc >> 4) ^ crc_nibble[crc & 0xFu];
    }
    return ~crc;
}
