/* The project's one CRC-32, shared by the saved images and the link frames. */
#ifndef DACPAINT_CRC32_H
#define DACPAINT_CRC32_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final xor 0xFFFFFFFF), a nibble at a time. */
uint32_t dp_crc32(const uint8_t *p, size_t n);

#ifdef __cplusplus
}
#endif

#endif
