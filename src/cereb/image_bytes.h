/* Private to the core: little-endian byte helpers of the saved images (cereb_save.c, context_save.c); their CRC is crc32.h's. */
#ifndef DACPAINT_IMAGE_BYTES_H
#define DACPAINT_IMAGE_BYTES_H

#include <stddef.h>
#include <stdint.h>

/* The low 16 bits of v at p, least significant byte first; returns the byte after them. */
static inline uint8_t *dp_le_put_u16(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    return p + 2;
}

static inline uint8_t *dp_le_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
    return p + 4;
}

static inline uint32_t dp_le_get_u16(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

static inline uint32_t dp_le_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* From two's complement bytes without an implementation-defined conversion. */
static inline int32_t dp_le_get_s32(const uint8_t *p)
{
    uint32_t u = dp_le_get_u32(p);
    return u <= (uint32_t)INT32_MAX ? (int32_t)u : (int32_t)(u - 0x80000000u) + INT32_MIN;
}

#endif
