/* The project's one CRC-32: saved images (cereb_save.c, context_save.c) and link frames (link.c) check with it. */
#include "dacpaint/crc32.h"

uint32_t dp_crc32(const uint8_t *p, size_t n)
{
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (unsigned b = 0; b < 8; ++b)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}
