/* CUnit suite of the plant-board link: CRC-32, COBS, frame checks, message packing (src/link). */
#include <CUnit/CUnit.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dacpaint/config.h"
#include "dacpaint/config_map.h"
#include "dacpaint/link.h"
#include "support/cu_run.h"

/* The standard check value of CRC-32/ISO-HDLC over "123456789". */
static void test_crc32(void)
{
    const uint8_t s[] = "123456789";
    CU_ASSERT_EQUAL(dp_crc32(s, 9), 0xCBF43926u);
    CU_ASSERT_EQUAL(dp_crc32(s, 0), 0u);
}

/* Known encodings (Cheshire & Baker's examples), then random round trips of every length up to 600. */
static void test_cobs(void)
{
    static const struct {
        uint8_t in[8];
        size_t n;
        uint8_t out[8];
        size_t m;
    } v[] = {
        {{0x00}, 1, {0x01, 0x01}, 2},
        {{0x00, 0x00}, 2, {0x01, 0x01, 0x01}, 3},
        {{0x11, 0x22, 0x00, 0x33}, 4, {0x03, 0x11, 0x22, 0x02, 0x33}, 5},
        {{0x11, 0x22, 0x33, 0x44}, 4, {0x05, 0x11, 0x22, 0x33, 0x44}, 5},
        {{0x11, 0x00, 0x00, 0x00}, 4, {0x02, 0x11, 0x01, 0x01, 0x01}, 5},
    };
    for (size_t i = 0; i < sizeof v / sizeof v[0]; ++i) {
        uint8_t out[16], back[16];
        CU_ASSERT_EQUAL_FATAL(dp_cobs_encode(v[i].in, v[i].n, out, sizeof out), v[i].m);
        CU_ASSERT_EQUAL(memcmp(out, v[i].out, v[i].m), 0);
        CU_ASSERT_EQUAL(dp_cobs_decode(out, v[i].m, back, sizeof back), v[i].n);
        CU_ASSERT_EQUAL(memcmp(back, v[i].in, v[i].n), 0);
        CU_ASSERT_EQUAL(dp_cobs_encode(v[i].in, v[i].n, out, v[i].m - 1), 0); /* one byte short */
    }
    uint32_t x = 12345;
    for (size_t n = 0; n <= 600; ++n) {
        uint8_t in[600], out[DP_COBS_MAX(600)], back[600];
        for (size_t i = 0; i < n; ++i) {
            x = x * 1664525u + 1013904223u;
            /* Long zero-free runs (the 254-byte groups) in half the cases, many zeros in the others. */
            in[i] = (n % 2) ? (uint8_t)((x >> 24) | 1u) : (uint8_t)((x >> 24) & 3u);
        }
        const size_t m = dp_cobs_encode(in, n, out, sizeof out);
        CU_ASSERT_FATAL(m > 0 && m <= DP_COBS_MAX(n));
        CU_ASSERT_PTR_NULL(memchr(out, 0, m));
        CU_ASSERT_EQUAL(dp_cobs_decode(out, m, back, sizeof back), n);
        CU_ASSERT_EQUAL(memcmp(back, in, n), 0);
        CU_ASSERT_EQUAL(dp_cobs_encode(in, n, out, m - 1), 0);
    }
    /* Malformed: a zero inside, a group running past the end. */
    const uint8_t z[] = {0x03, 0x11, 0x00}, over[] = {0x05, 0x11, 0x22};
    uint8_t back[8];
    CU_ASSERT_EQUAL(dp_cobs_decode(z, sizeof z, back, sizeof back), 0);
    CU_ASSERT_EQUAL(dp_cobs_decode(over, sizeof over, back, sizeof back), 0);
}

/* Feeds bytes; the number of valid frames received, the last one in *f. */
static int feed(dp_link_rx_t *rx, const uint8_t *p, size_t n, dp_link_frame_t *f)
{
    int got = 0;
    for (size_t i = 0; i < n; ++i)
        got += dp_link_rx_byte(rx, p[i], f);
    return got;
}

static void test_frames(void)
{
    uint8_t payload[DP_LINK_MAX_PAYLOAD + 1], wire[DP_LINK_MAX_WIRE + 8];
    for (size_t i = 0; i < sizeof payload; ++i)
        payload[i] = (uint8_t)(i * 7u); /* zeros every 256/7 bytes: COBS groups of every length */
    dp_link_rx_t rx;
    dp_link_rx_init(&rx);
    dp_link_frame_t f;
    const size_t lens[] = {0, 1, 25, 200, DP_LINK_MAX_PAYLOAD};
    for (size_t t = 0; t < sizeof lens / sizeof lens[0]; ++t) {
        const size_t n = dp_link_encode(DP_LINK_SENSOR, (uint16_t)(0xFFF0u + t), payload, lens[t], wire, sizeof wire);
        CU_ASSERT_FATAL(n > 0 && n <= DP_LINK_MAX_WIRE);
        CU_ASSERT_EQUAL(wire[n - 1], 0);
        CU_ASSERT_PTR_NULL(memchr(wire, 0, n - 1));
        CU_ASSERT_EQUAL_FATAL(feed(&rx, wire, n, &f), 1);
        CU_ASSERT_EQUAL(f.version, DP_LINK_VERSION);
        CU_ASSERT_EQUAL(f.type, DP_LINK_SENSOR);
        CU_ASSERT_EQUAL(f.seq, 0xFFF0u + t);
        CU_ASSERT_EQUAL(f.len, lens[t]);
        CU_ASSERT_EQUAL(memcmp(f.payload, payload, lens[t]), 0);
    }
    CU_ASSERT_EQUAL(dp_link_encode(1, 0, payload, DP_LINK_MAX_PAYLOAD + 1, wire, sizeof wire), 0);
    CU_ASSERT_EQUAL(dp_link_encode(1, 0, payload, 10, wire, 5), 0);

    /* Every single-bit error in a frame is refused (CRC-32 detects all of them), counted, and the next passes. */
    const size_t n = dp_link_encode(DP_LINK_SENSOR | DP_LINK_REPLY, 77, payload, 30, wire, sizeof wire);
    uint32_t refused = 0;
    for (size_t i = 0; i + 1 < n; ++i)
        for (unsigned b = 0; b < 8; ++b) {
            uint8_t bad[DP_LINK_MAX_WIRE + 8];
            memcpy(bad, wire, n);
            bad[i] ^= (uint8_t)(1u << b);
            dp_link_rx_init(&rx);
            const int got = feed(&rx, bad, n, &f); /* a bit turned into 0x00 splits it: two bad frames */
            refused += got == 0;
            CU_ASSERT_EQUAL(got, 0);
            CU_ASSERT_EQUAL(feed(&rx, wire, n, &f), 1);
            CU_ASSERT_EQUAL(f.seq, 77);
        }
    CU_ASSERT_EQUAL(refused, (n - 1) * 8);

    /* Another version; a line that never ends a frame; idle delimiters; resynchronisation after each. */
    dp_link_rx_init(&rx);
    uint8_t raw[8] = {DP_LINK_VERSION + 1u, DP_LINK_HELLO, 1, 0};
    dp_link_put_u32(raw + 4, dp_crc32(raw, 4));
    uint8_t enc[16];
    const size_t m = dp_cobs_encode(raw, 8, enc, sizeof enc);
    enc[m] = 0;
    CU_ASSERT_EQUAL(feed(&rx, enc, m + 1, &f), 0);
    CU_ASSERT_EQUAL(rx.bad_version, 1);
    for (size_t i = 0; i < 3 * sizeof rx.buf; ++i)
        CU_ASSERT_EQUAL(dp_link_rx_byte(&rx, 0x41, &f), 0);
    CU_ASSERT_EQUAL(dp_link_rx_byte(&rx, 0, &f), 0);
    CU_ASSERT_EQUAL(rx.too_long, 1);
    const uint8_t idle[3] = {0, 0, 0};
    CU_ASSERT_EQUAL(feed(&rx, idle, 3, &f), 0);
    CU_ASSERT_EQUAL(feed(&rx, wire, n, &f), 1);
    CU_ASSERT_EQUAL(rx.frames, 1);
    CU_ASSERT_EQUAL(rx.bad_crc + rx.bad_cobs, 0);
}

/* The default config's controller through CONFIG: the same structs back, the same hash on both sides. */
static void test_config(void)
{
    dp_config_t cfg;
    dp_config_default(&cfg);
    dp_cereb_config_t cc, cc2;
    dp_reactive_config_t rc, rc2;
    dp_error_t why;
    CU_ASSERT_EQUAL_FATAL(dp_config_map_cereb(&cfg, &cc, &why), DP_OK);
    CU_ASSERT_EQUAL_FATAL(dp_config_map_reactive(&cfg, 4242u, &rc, &why), DP_OK);
    rc.home_q24[0] = -123456;             /* negative values through the two's complement packing */
    rc.response = DP_RX_RESPONSE_CORRECT; /* the corrective primitive travels (link version 3) */
    rc.correct_q24 = 503316;
    uint8_t p[DP_LINK_CONFIG_MAX_BYTES];
    const size_t n = dp_link_put_config(&cc, &rc, 1, 1183, p);
    CU_ASSERT(n <= DP_LINK_CONFIG_MAX_BYTES && n <= DP_LINK_MAX_PAYLOAD);
    uint8_t adaptive = 0;
    uint16_t image = 0;
    CU_ASSERT_EQUAL_FATAL(dp_link_get_config(p, n, &cc2, &rc2, &adaptive, &image), DP_OK);
    CU_ASSERT_EQUAL(adaptive, 1);
    CU_ASSERT_EQUAL(image, 1183);
    CU_ASSERT_EQUAL(dp_link_config_hash(&cc2, &rc2, adaptive, image), dp_crc32(p, n));
    CU_ASSERT_EQUAL(dp_link_config_hash(&cc2, &rc2, adaptive, image), dp_link_config_hash(&cc, &rc, 1, 1183));
    CU_ASSERT_EQUAL(rc2.home_q24[0], -123456);
    CU_ASSERT_EQUAL(rc2.seed, 4242u);
    CU_ASSERT_EQUAL(rc2.response, DP_RX_RESPONSE_CORRECT);
    CU_ASSERT_EQUAL(rc2.correct_q24, 503316);
    CU_ASSERT_EQUAL(memcmp(cc2.c_decay_q31, cc.c_decay_q31, cc.n_replicas * sizeof cc.c_decay_q31[0]), 0);
    CU_ASSERT_EQUAL(memcmp(cc2.c_rise_q31, cc.c_rise_q31, cc.n_replicas * sizeof cc.c_rise_q31[0]), 0);
    CU_ASSERT_EQUAL(cc2.eta_q31, cc.eta_q31);
    /* Any coefficient changed changes the hash. */
    cc2.eta_q31 += 1;
    CU_ASSERT_NOT_EQUAL(dp_link_config_hash(&cc2, &rc2, 1, 1183), dp_link_config_hash(&cc, &rc, 1, 1183));
    CU_ASSERT_EQUAL(dp_link_get_config(p, n - 1, &cc2, &rc2, &adaptive, &image), DP_E_FORMAT);
    p[20] = DP_CEREB_MAX_REPLICAS + 1;
    CU_ASSERT_EQUAL(dp_link_get_config(p, n, &cc2, &rc2, &adaptive, &image), DP_E_FORMAT);
}

static void test_messages(void)
{
    uint8_t p[DP_LINK_MAX_PAYLOAD];
    dp_link_sensor_t s = {{{INT32_MIN, INT32_MAX}, -1, 1 << 30, {0xFEDCBA98u, 1, 77}, 0x80000001u, 1}, 1, {-5, 7}}, s2;
    CU_ASSERT_EQUAL(dp_link_put_sensor(&s, p), DP_LINK_SENSOR_BYTES);
    CU_ASSERT_EQUAL_FATAL(dp_link_get_sensor(p, DP_LINK_SENSOR_BYTES, &s2), DP_OK);
    CU_ASSERT_EQUAL(s2.in.x_q24[0], INT32_MIN);
    CU_ASSERT_EQUAL(s2.in.x_q24[1], INT32_MAX);
    CU_ASSERT_EQUAL(s2.in.d_q24, -1);
    CU_ASSERT_EQUAL(s2.in.us_q30, 1 << 30);
    CU_ASSERT_EQUAL(s2.set_home, 1);
    CU_ASSERT_EQUAL(s2.home_q24[0], -5);
    CU_ASSERT_EQUAL(s2.home_q24[1], 7);
    /* issue #23's inputs travel (link version 3): the push, the border's side, inside; back is the step's own */
    CU_ASSERT_EQUAL(s2.in.push.turn, 0xFEDCBA98u);
    CU_ASSERT_EQUAL(s2.in.push.valid, 1);
    CU_ASSERT_EQUAL(s2.in.push.back_q24, 0);
    CU_ASSERT_EQUAL(s2.in.outward_turn, 0x80000001u);
    CU_ASSERT_EQUAL(s2.in.inside, 1);
    p[29] = 2; /* valid is 0 or 1 */
    CU_ASSERT_EQUAL(dp_link_get_sensor(p, DP_LINK_SENSOR_BYTES, &s2), DP_E_FORMAT);
    p[29] = 1;
    p[16] = 2;
    CU_ASSERT_EQUAL(dp_link_get_sensor(p, DP_LINK_SENSOR_BYTES, &s2), DP_E_FORMAT);

    dp_link_command_t c, c2;
    memset(&c, 0, sizeof c);
    c.status = DP_LINK_CMD_STEP;
    c.out.target_q24[0] = -3;
    c.out.target_q24[1] = 1 << 22;
    c.out.h_q30 = 1 << 30;
    c.out.cr_q30 = 12345;
    c.out.e_q30 = -2000000000;
    c.out.cs = 0x1F;
    c.out.new_target = 2;
    c.out.mode = DP_RX_HOME;
    c.out.cause = DP_RX_CAUSE_ANTICIP;
    c.out.dir.turn = 0x40000000u;
    c.out.dir.valid = 1;
    c.out.dir.back_q24 = -123456;
    CU_ASSERT_EQUAL(dp_link_put_command(&c, p), DP_LINK_COMMAND_BYTES);
    CU_ASSERT_EQUAL_FATAL(dp_link_get_command(p, DP_LINK_COMMAND_BYTES, &c2), DP_OK);
    CU_ASSERT_EQUAL(memcmp(&c2.out.target_q24, &c.out.target_q24, sizeof c.out.target_q24), 0);
    CU_ASSERT_EQUAL(c2.out.e_q30, c.out.e_q30);
    CU_ASSERT_EQUAL(c2.out.cs, 0x1F);
    CU_ASSERT_EQUAL(c2.out.cause, DP_RX_CAUSE_ANTICIP);
    CU_ASSERT_EQUAL(c2.out.dir.turn, 0x40000000u);
    CU_ASSERT_EQUAL(c2.out.dir.valid, 1);
    CU_ASSERT_EQUAL(c2.out.dir.back_q24, -123456);
    p[23] = 4; /* no such mode */
    CU_ASSERT_EQUAL(dp_link_get_command(p, DP_LINK_COMMAND_BYTES, &c2), DP_E_FORMAT);
    CU_ASSERT_EQUAL(dp_link_get_command(p, DP_LINK_COMMAND_BYTES - 1, &c2), DP_E_FORMAT);

    dp_link_hello_t h = {0xDEADBEEFu, DP_LINK_T_M0, DP_LINK_F_HELD, 65535, 0x01020304u, 16, 100, 2232, 1000, 632, 3},
                    h2;
    CU_ASSERT_EQUAL(dp_link_put_hello(&h, p), DP_LINK_HELLO_BYTES);
    CU_ASSERT_EQUAL_FATAL(dp_link_get_hello(p, DP_LINK_HELLO_BYTES, &h2), DP_OK);
    CU_ASSERT_EQUAL(memcmp(&h, &h2, sizeof h), 0);
    dp_link_stats_t st = {300, 0xFFFFFFFFu, 12345, 16000, 632, 6028}, st2;
    CU_ASSERT_EQUAL(dp_link_put_stats(&st, p), DP_LINK_STATS_BYTES);
    CU_ASSERT_EQUAL_FATAL(dp_link_get_stats(p, DP_LINK_STATS_BYTES, &st2), DP_OK);
    CU_ASSERT_EQUAL(memcmp(&st, &st2, sizeof st), 0);

    uint8_t data[DP_LINK_CHUNK];
    for (size_t i = 0; i < sizeof data; ++i)
        data[i] = (uint8_t)i;
    const size_t n = dp_link_put_chunk(384, 1183, data, DP_LINK_CHUNK, p);
    uint16_t off, tot;
    const uint8_t *d;
    size_t dn;
    CU_ASSERT_EQUAL_FATAL(dp_link_get_chunk(p, n, &off, &tot, &d, &dn), DP_OK);
    CU_ASSERT(off == 384 && tot == 1183 && dn == DP_LINK_CHUNK && memcmp(d, data, dn) == 0);
    dp_link_put_chunk(1100, 1183, data, 100, p); /* past the end of the image */
    CU_ASSERT_EQUAL(dp_link_get_chunk(p, 104, &off, &tot, &d, &dn), DP_E_FORMAT);
    CU_ASSERT_EQUAL(dp_link_get_chunk(p, 3, &off, &tot, &d, &dn), DP_E_FORMAT);
}

int main(void)
{
    if (CU_initialize_registry() != CUE_SUCCESS)
        return 1;
    CU_pSuite s = CU_add_suite("link", NULL, NULL);
    CU_add_test(s, "CRC-32 check value", test_crc32);
    CU_add_test(s, "COBS: known encodings, round trips, malformed input", test_cobs);
    CU_add_test(s, "frames: fields, every bit error refused, resynchronisation", test_frames);
    CU_add_test(s, "CONFIG: round trip and hash", test_config);
    CU_add_test(s, "SENSOR, COMMAND, HELLO, STATS, chunks: round trips and refusals", test_messages);
    return dp_cu_run();
}
