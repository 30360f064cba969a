/* Status codes returned by every init, load and conversion of the project; 0 is success. */
#ifndef DACPAINT_STATUS_H
#define DACPAINT_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    DP_OK = 0,
    DP_E_RANGE = 1,    /* a parameter is outside its documented range */
    DP_E_CAPACITY = 2, /* the caller's buffers or the compile-time capacity are too small */
    DP_E_FORMAT = 3,   /* a byte image is not in the expected format (magic, size, checksum) */
    DP_E_VERSION = 4,  /* a byte image has a version this build does not read */
    DP_E_MISMATCH = 5, /* a saved state belongs to another configuration */
    DP_E_NOTFINITE = 6 /* NaN or infinity given where a number is needed */
} dp_status_t;

#ifdef __cplusplus
}
#endif

#endif
