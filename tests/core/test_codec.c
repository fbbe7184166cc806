/* CAN codec: raw bits (both byte orders), sign extension, scale/offset, saturation and
 * wrapping, invalid_raw, DLC and direction checks, look-up, and a round trip of every
 * input frame of the generated tables. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "landd_codec.h"
#include "landd_frames.h"

static landd_bits_t le(unsigned start, unsigned length)
{
    landd_bits_t b = {(uint16_t)start, (uint8_t)length, LANDD_LITTLE_ENDIAN};
    return b;
}

static landd_bits_t be(unsigned start, unsigned length)
{
    landd_bits_t b = {(uint16_t)start, (uint8_t)length, LANDD_BIG_ENDIAN};
    return b;
}

static uint64_t get(const uint8_t *data, size_t len, landd_bits_t b)
{
    uint64_t raw = 0xDEADu;
    assert_true(landd_bits_get(data, len, &b, &raw));
    return raw;
}

/* A scaled field for physical-value tests: raw = (v + 10) / 0.5 in 8 unsigned bits. */
static landd_field_t scaled_field(void)
{
    landd_field_t f = {"t", {8u, 8u, LANDD_LITTLE_ENDIAN}, false, false, true, 255, 0, 100, 0.5f, -10.0f, -10.0f, 40.0f};
    return f;
}

static void test_little_endian_get(void **state)
{
    (void)state;
    const uint8_t d[8] = {0x34, 0x12, 0xF0, 0x0F, 0x00, 0x00, 0x00, 0x80};
    assert_int_equal(get(d, 8, le(0, 16)), 0x1234u);
    assert_int_equal(get(d, 8, le(4, 8)), 0x23u);   /* crosses a byte boundary */
    assert_int_equal(get(d, 8, le(20, 8)), 0xFFu);
    assert_int_equal(get(d, 8, le(63, 1)), 1u);
    assert_true(get(d, 8, le(0, 64)) == 0x800000000FF01234ULL);
}

static void test_big_endian_get(void **state)
{
    (void)state;
    const uint8_t d[8] = {0x12, 0x34, 0x56, 0x0A, 0xB0, 0x00, 0x00, 0x01};
    assert_int_equal(get(d, 8, be(7, 16)), 0x1234u);  /* MSB at bit 7 of byte 0 */
    assert_int_equal(get(d, 8, be(7, 24)), 0x123456u);
    assert_int_equal(get(d, 8, be(27, 8)), 0xABu);    /* bits 3..0 of byte 3, then 7..4 of byte 4 */
    assert_int_equal(get(d, 8, be(7, 1)), 0u);
    assert_int_equal(get(d, 8, be(4, 1)), 1u);        /* 0x12 = 0b0001_0010: bit 4 set */
    assert_int_equal(get(d, 8, be(7, 64)), 0x1234560AB0000001ULL);
    assert_int_equal(get(d, 8, be(56, 1)), 1u);       /* bit 0 of the last byte */
    const uint8_t e[4] = {0x0A, 0xC0, 0x5A, 0x80};
    assert_int_equal(get(e, 4, be(3, 6)), 0x2Bu);     /* 1010 from byte 0, then 11 from bits 7..6 of byte 1 */
    assert_int_equal(get(e, 4, be(12, 15)), 0x16Au);   /* bits 4..0 of byte 1, byte 2, bits 7..6 of byte 3 */
}

static void test_put_both_orders_round_trip(void **state)
{
    (void)state;
    const landd_bits_t fields[] = {le(0, 1), le(3, 13), le(17, 33), le(0, 64), be(7, 64), be(3, 12), be(62, 7), be(0, 1),
                                   be(3, 6), be(12, 15), be(21, 30)};
    for (size_t i = 0; i < sizeof(fields) / sizeof(fields[0]); i++) {
        uint8_t d[8];
        memset(d, 0xA5, sizeof(d));
        const uint64_t v = 0x0123456789ABCDEFULL & landd_raw_mask(fields[i].length);
        assert_true(landd_bits_put(d, sizeof(d), &fields[i], v));
        assert_int_equal(get(d, sizeof(d), fields[i]), v);
    }
}

static void test_put_keeps_neighbours_and_wraps(void **state)
{
    (void)state;
    uint8_t d[2] = {0xFF, 0xFF};
    const landd_bits_t b = le(4, 8);
    assert_true(landd_bits_put(d, 2, &b, 0x1100u)); /* only the low 8 bits: 0x00 */
    assert_int_equal(d[0], 0x0F);
    assert_int_equal(d[1], 0xF0);
    uint8_t m[2] = {0xFF, 0xFF};
    const landd_bits_t mb = be(3, 8);
    assert_true(landd_bits_put(m, 2, &mb, 0u));
    assert_int_equal(m[0], 0xF0);
    assert_int_equal(m[1], 0x0F);
}

static void test_fit_rejects_fields_outside_payload(void **state)
{
    (void)state;
    uint8_t d[8] = {0};
    uint64_t raw = 0;
    const landd_bits_t past_end = le(60, 8);
    const landd_bits_t be_past_end = be(7, 16);
    const landd_bits_t zero = le(0, 0);
    const landd_bits_t too_wide = le(0, 65);
    const landd_bits_t bad_order = {0u, 8u, 7u};
    assert_false(landd_bits_get(d, 8, &past_end, &raw));
    assert_false(landd_bits_fit(&be_past_end, 1));
    assert_true(landd_bits_fit(&be_past_end, 2));
    assert_false(landd_bits_fit(&zero, 8));
    assert_false(landd_bits_fit(&too_wide, 8));
    assert_false(landd_bits_fit(&bad_order, 8));
    assert_false(landd_bits_fit(NULL, 8));
    assert_false(landd_bits_fit(&zero, LANDD_CODEC_MAX_LEN + 1u));
    assert_false(landd_bits_get(NULL, 8, &past_end, &raw));
    assert_false(landd_bits_put(NULL, 8, &past_end, 0u));
    const landd_bits_t fd = le(500, 12); /* CAN FD: 64 bytes */
    uint8_t big[LANDD_CODEC_MAX_LEN] = {0};
    assert_true(landd_bits_put(big, sizeof(big), &fd, 0xABCu));
    assert_int_equal(get(big, sizeof(big), fd), 0xABCu);
}

static void test_sign_extension(void **state)
{
    (void)state;
    assert_int_equal(landd_sign_extend(0x1000u, 13), -4096);
    assert_int_equal(landd_sign_extend(0x0FFFu, 13), 4095);
    assert_int_equal(landd_sign_extend(0x1FFFu, 13), -1);
    assert_int_equal(landd_sign_extend(0x8000u, 16), -32768);
    assert_int_equal(landd_sign_extend(0xFFFFu, 16), -1);
    assert_int_equal(landd_sign_extend(0x7FFFu, 16), 32767);
    assert_true(landd_sign_extend(0x8000000000000000ULL, 64) == INT64_MIN);
    assert_int_equal(landd_sign_extend(UINT64_MAX, 64), -1);
    assert_int_equal(landd_sign_extend(0x1F0u, 4), 0); /* only the low bits count */
    assert_int_equal(landd_sign_extend(1u, 0), 0);
}

static void test_saturation(void **state)
{
    (void)state;
    assert_int_equal(landd_saturate(300u, 8), 255u);
    assert_int_equal(landd_saturate(255u, 8), 255u);
    assert_int_equal(landd_saturate(2u, 1), 1u);
    assert_true(landd_saturate(UINT64_MAX, 64) == UINT64_MAX);
    uint8_t d[2] = {0};
    const landd_bits_t b = le(4, 8);
    assert_true(landd_put_saturated(d, 2, &b, 1000u));
    assert_int_equal(get(d, 2, b), 255u);
    assert_true(landd_bits_put(d, 2, &b, 1000u)); /* the wrapping put: 1000 mod 256 */
    assert_int_equal(get(d, 2, b), 1000u % 256u);
}

static void test_scale_offset(void **state)
{
    (void)state;
    const landd_field_t f = scaled_field();
    uint8_t d[2] = {0};
    assert_int_equal(landd_field_encode(&f, 12.5f, d, 2), LANDD_CODEC_OK);
    assert_int_equal(d[1], 45); /* (12.5 + 10) / 0.5 */
    float v = 0.0f;
    assert_int_equal(landd_field_decode(&f, d, 2, &v), LANDD_CODEC_OK);
    assert_float_equal(v, 12.5f, 1e-6f);
    assert_int_equal(landd_field_encode(&f, 12.6f, d, 2), LANDD_CODEC_OK); /* rounds to nearest */
    assert_int_equal(d[1], 45);
    assert_int_equal(landd_field_encode(&f, 12.8f, d, 2), LANDD_CODEC_OK);
    assert_int_equal(d[1], 46);
    assert_int_equal(landd_field_encode(&f, -10.0f, d, 2), LANDD_CODEC_OK);
    assert_int_equal(d[1], 0);
    assert_int_equal(landd_field_encode(&f, 40.0f, d, 2), LANDD_CODEC_OK);
    assert_int_equal(d[1], 100);
}

/* 9 * 0.1f is 0.90000004f in float arithmetic: a legal maximum must still decode inside
 * [min, max], or the core would reject it as out of range. */
static void test_decode_keeps_extremes_in_range(void **state)
{
    (void)state;
    const landd_field_t f = {"x", {0u, 8u, LANDD_LITTLE_ENDIAN}, true, false, false, 0, -9, 9, 0.1f, 0.0f, -0.9f, 0.9f};
    uint8_t d[1] = {9};
    float v = 0.0f;
    assert_int_equal(landd_field_decode(&f, d, 1, &v), LANDD_CODEC_OK);
    assert_true(v <= 0.9f);
    assert_float_equal(v, 0.9f, 1e-6f);
    d[0] = (uint8_t)(256 - 9);
    assert_int_equal(landd_field_decode(&f, d, 1, &v), LANDD_CODEC_OK);
    assert_true(v >= -0.9f);
    assert_float_equal(v, -0.9f, 1e-6f);
}

/* The decode's 32-bit path (landd_codec.c value_bits, raw_value, raw_to_float) against the
 * 64-bit arithmetic it replaced: the widest value fields, signed and unsigned, across five
 * bytes, in both byte orders, at the ends of their ranges; and the written-out fit test
 * against landd_bits_fit at the payload's edge. */
static void test_decode_widest_fields_as_64_bit_arithmetic(void **state)
{
    (void)state;
    landd_field_t u = {"u", {4u, 32u, LANDD_LITTLE_ENDIAN}, false, false, false, 0, 0, 4294967295LL, 1.0f, 0.0f,
                       0.0f, 4294967296.0f};
    landd_field_t s = {"s", {4u, 32u, LANDD_LITTLE_ENDIAN}, true, false, false, 0, -2147483648LL, 2147483647LL, 1.0f,
                       0.0f, -2147483648.0f, 2147483648.0f};
    const uint32_t raws[] = {0u, 1u, 0x7FFFFFFFu, 0x80000000u, 0x80000001u, 0xFFFFFFF0u, 0xFFFFFFFFu, 0x12345678u};
    for (unsigned i = 0; i < sizeof raws / sizeof raws[0]; i++) {
        for (unsigned order = 0; order < 2u; order++) {
            uint8_t d[5] = {0};
            u.bits = (order == 0u) ? le(4u, 32u) : be(3u, 32u); /* big endian: MSB bit 3 of byte 0 */
            s.bits = u.bits;
            assert_true(landd_bits_put(d, sizeof d, &u.bits, raws[i]));
            float v = 0.0f;
            assert_int_equal(landd_field_decode(&u, d, sizeof d, &v), LANDD_CODEC_OK);
            assert_true(v == (float)(int64_t)raws[i]);
            assert_int_equal(landd_field_decode(&s, d, sizeof d, &v), LANDD_CODEC_OK);
            assert_true(v == (float)landd_sign_extend(raws[i], 32u));
        }
    }
    /* 13 signed bits, big endian, across two bytes: -4096 and 4095 */
    const landd_field_t z = {"z", {7u, 13u, LANDD_BIG_ENDIAN}, true, false, false, 0, -4096, 4095, 0.5f, 1.0f,
                             -2047.0f, 2048.5f};
    uint8_t d2[2] = {0};
    float v = 0.0f;
    assert_true(landd_bits_put(d2, 2, &z.bits, 0x1000u));
    assert_int_equal(landd_field_decode(&z, d2, 2, &v), LANDD_CODEC_OK);
    assert_true(v == -2047.0f);
    assert_true(landd_bits_put(d2, 2, &z.bits, 0x0FFFu));
    assert_int_equal(landd_field_decode(&z, d2, 2, &v), LANDD_CODEC_OK);
    assert_true(v == 2048.5f);
    /* the fit test: a field ending on the payload's last bit fits, one bit further does not */
    landd_field_t e = {"e", {60u, 4u, LANDD_LITTLE_ENDIAN}, false, false, false, 0, 0, 15, 1.0f, 0.0f, 0.0f, 15.0f};
    uint8_t d8[8] = {0, 0, 0, 0, 0, 0, 0, 0xA0u};
    assert_int_equal(landd_field_decode(&e, d8, 8, &v), LANDD_CODEC_OK);
    assert_true(v == 10.0f);
    e.bits.start = 61u;
    assert_int_equal(landd_field_decode(&e, d8, 8, &v), LANDD_CODEC_ERR_ARG);
    e.bits.start = 0u;
    e.bits.length = 0u;
    assert_int_equal(landd_field_decode(&e, d8, 8, &v), LANDD_CODEC_ERR_ARG);
    e.bits.length = 4u;
    assert_int_equal(landd_field_decode(&e, NULL, 8, &v), LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_field_decode(&e, d8, LANDD_CODEC_MAX_LEN + 1u, &v), LANDD_CODEC_ERR_ARG);
}

static void test_encode_rejects(void **state)
{
    (void)state;
    landd_field_t f = scaled_field();
    uint8_t d[2] = {0x11, 0x22};
    assert_int_equal(landd_field_encode(&f, 40.5f, d, 2), LANDD_CODEC_ERR_RANGE);
    assert_int_equal(landd_field_encode(&f, -10.5f, d, 2), LANDD_CODEC_ERR_RANGE);
    assert_int_equal(landd_field_encode(&f, INFINITY, d, 2), LANDD_CODEC_ERR_NOT_FINITE);
    assert_int_equal(d[1], 0x22); /* untouched */
    assert_int_equal(landd_field_encode(&f, NAN, d, 2), LANDD_CODEC_OK);
    assert_int_equal(d[1], 255); /* invalid_raw */
    f.has_invalid = false;
    assert_int_equal(landd_field_encode(&f, NAN, d, 2), LANDD_CODEC_ERR_NOT_FINITE);
    f.integral = true;
    assert_int_equal(landd_field_encode(&f, 1.5f, d, 2), LANDD_CODEC_ERR_RANGE);
    assert_int_equal(landd_field_encode(&f, 2.0f, d, 2), LANDD_CODEC_OK);
    assert_int_equal(landd_field_encode(&f, 2.0f, d, 1), LANDD_CODEC_ERR_ARG); /* outside the payload */
    f.scale = 0.0f;
    assert_int_equal(landd_field_encode(&f, 2.0f, d, 2), LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_field_encode(NULL, 2.0f, d, 2), LANDD_CODEC_ERR_ARG);
}

static void test_decode_invalid_and_out_of_range_are_nan(void **state)
{
    (void)state;
    const landd_field_t f = scaled_field();
    uint8_t d[2] = {0, 255};
    float v = 0.0f;
    assert_int_equal(landd_field_decode(&f, d, 2, &v), LANDD_CODEC_NOT_AVAILABLE);
    assert_true(isnan(v));
    d[1] = 101; /* one step past max */
    assert_int_equal(landd_field_decode(&f, d, 2, &v), LANDD_CODEC_OUT_OF_RANGE);
    assert_true(isnan(v));
    d[1] = 100;
    assert_int_equal(landd_field_decode(&f, d, 2, &v), LANDD_CODEC_OK);
    assert_float_equal(v, 40.0f, 1e-6f);
}

static void test_unpack_says_why_each_field_is_unusable(void **state)
{
    (void)state;
    float in[LANDD_GROUP_LOCAL_VELOCITY_COUNT] = {1.0f, 2.0f, NAN, -3.0f, 1.0f, 1.0f, 1.0f};
    uint8_t d[LANDD_FRAME_LOCAL_VELOCITY_DLC];
    assert_int_equal(landd_frame_pack_input(LANDD_FRAME_LOCAL_VELOCITY, in, d), LANDD_CODEC_OK);
    float out[LANDD_FRAMES_MAX_VALUES];
    landd_field_faults_t why = {0u, 0u};
    assert_int_equal(landd_frame_unpack(LANDD_FRAME_LOCAL_VELOCITY, d, sizeof(d), out, &why), LANDD_CODEC_SOME_BAD);
    assert_int_equal(why.not_available, 1u << LANDD_FIELD_LOCAL_VELOCITY_VZ);
    assert_int_equal(why.out_of_range, 0u);
    assert_true(isnan(out[LANDD_FIELD_LOCAL_VELOCITY_VZ]));
    assert_float_equal(out[LANDD_FIELD_LOCAL_VELOCITY_VX], 1.0f, 0.005f); /* the others still decode */
    assert_float_equal(out[LANDD_FIELD_LOCAL_VELOCITY_Z_DERIV], -3.0f, 0.005f);
    /* vx raw 20000 = 200 m/s: encodable, but outside inputs.yaml's [-100, 100] */
    const landd_bits_t vx = landd_frames[LANDD_FRAME_LOCAL_VELOCITY].fields[LANDD_FIELD_LOCAL_VELOCITY_VX].bits;
    assert_true(landd_bits_put(d, sizeof(d), &vx, 20000u));
    assert_int_equal(landd_frame_unpack(LANDD_FRAME_LOCAL_VELOCITY, d, sizeof(d), out, &why), LANDD_CODEC_SOME_BAD);
    assert_int_equal(why.not_available, 1u << LANDD_FIELD_LOCAL_VELOCITY_VZ);
    assert_int_equal(why.out_of_range, 1u << LANDD_FIELD_LOCAL_VELOCITY_VX);
    assert_true(isnan(out[LANDD_FIELD_LOCAL_VELOCITY_VX]));
}

static void test_wrong_dlc_rejected(void **state)
{
    (void)state;
    uint8_t d[LANDD_FRAMES_MAX_DLC + 1u] = {0};
    float out[LANDD_FRAMES_MAX_VALUES];
    out[0] = 42.0f;
    landd_field_faults_t bad = {99u, 99u};
    const unsigned fr = LANDD_FRAME_DISTANCE;
    assert_int_equal(landd_frame_unpack(fr, d, LANDD_FRAME_DISTANCE_DLC - 1u, out, &bad), LANDD_CODEC_ERR_DLC);
    assert_int_equal(landd_frame_unpack(fr, d, LANDD_FRAME_DISTANCE_DLC + 1u, out, &bad), LANDD_CODEC_ERR_DLC);
    assert_int_equal(landd_frame_unpack(fr, d, 0u, out, &bad), LANDD_CODEC_ERR_DLC);
    assert_float_equal(out[0], 42.0f, 0.0f); /* nothing decoded */
    assert_int_equal(bad.not_available | bad.out_of_range, 0u);
    assert_int_equal(landd_frame_unpack(fr, d, LANDD_FRAME_DISTANCE_DLC, out, &bad), LANDD_CODEC_OK);
}

static void test_direction_and_arguments(void **state)
{
    (void)state;
    uint8_t d[LANDD_FRAMES_MAX_DLC] = {0};
    float v[LANDD_FRAMES_MAX_VALUES] = {0};
    landd_output_t out;
    landd_node_counters_t node;
    memset(&out, 0, sizeof(out));
    memset(&node, 0, sizeof(node));
    assert_int_equal(landd_frame_unpack(LANDD_FRAME_LAND_STATE, d, LANDD_FRAME_LAND_STATE_DLC, v, NULL),
                     LANDD_CODEC_ERR_DIRECTION);
    assert_int_equal(landd_frame_pack_input(LANDD_FRAME_LAND_STATE, v, d), LANDD_CODEC_ERR_DIRECTION);
    assert_int_equal(landd_frame_pack(LANDD_FRAME_DISTANCE, &out, &node, 0u, d), LANDD_CODEC_ERR_DIRECTION);
    assert_int_equal(landd_frame_unpack(LANDD_N_FRAMES, d, 8u, v, NULL), LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_frame_unpack(LANDD_FRAME_DISTANCE, NULL, LANDD_FRAME_DISTANCE_DLC, v, NULL),
                     LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_frame_unpack(LANDD_FRAME_DISTANCE, d, LANDD_FRAME_DISTANCE_DLC, NULL, NULL),
                     LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_frame_pack_input(LANDD_N_FRAMES, v, d), LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_frame_pack_input(LANDD_FRAME_DISTANCE, NULL, d), LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_frame_pack(LANDD_N_FRAMES, &out, &node, 0u, d), LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_pack_land_state(NULL, &node, 0u, d), LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_pack_land_state(&out, NULL, 0u, d), LANDD_CODEC_ERR_ARG);
    assert_int_equal(landd_pack_land_state(&out, &node, 0u, NULL), LANDD_CODEC_ERR_ARG);
    assert_null(landd_node_counter(&node, LANDD_N_NODE_COUNTERS));
    assert_null(landd_node_counter(NULL, 0u));
}

static void test_lookup(void **state)
{
    (void)state;
    assert_int_equal(landd_frame_lookup(LANDD_FRAME_LOCAL_VELOCITY_ID, false), LANDD_FRAME_LOCAL_VELOCITY);
    assert_int_equal(landd_frame_lookup(LANDD_FRAME_LAND_STATE_ID, false), LANDD_FRAME_LAND_STATE);
    assert_int_equal(landd_frame_lookup(LANDD_FRAME_LOCAL_VELOCITY_ID, true), -1); /* same number, extended */
    assert_int_equal(landd_frame_lookup(0x7FFu, false), -1);
    assert_int_equal(landd_frame_lookup(0x1FFFFFFFu, true), -1);
    assert_int_equal(landd_frame_lookup(UINT32_MAX, false), -1);
    for (unsigned i = 0; i < LANDD_N_FRAMES; i++) {
        assert_int_equal(landd_frame_lookup(landd_frames[i].id, landd_frames[i].extended), (int)i);
    }
}

static void test_pack_outputs_wrap_and_saturate(void **state)
{
    (void)state;
    landd_output_t out;
    landd_node_counters_t node;
    memset(&out, 0, sizeof(out));
    memset(&node, 0, sizeof(node));
    out.states = LANDD_STATE_LANDED | LANDD_STATE_DISARM_REQUEST;
    out.conditions = LANDD_COND_LOW_THRUST | LANDD_COND_MINIMUM_THRUST;
    node.lost_groups = 0x1FFFFu;  /* wider than its 16-bit field: wraps to 0xFFFF */
    node.rejected_dlc = 257u;     /* 8-bit field: wraps to 1 */
    uint8_t d[LANDD_FRAMES_MAX_DLC];
    memset(d, 0xEE, sizeof(d));
    assert_int_equal(landd_pack_land_state(&out, &node, 200u, d), LANDD_CODEC_OK);
    const landd_frame_info_t *f = &landd_frames[LANDD_FRAME_LAND_STATE];
    const landd_out_field_t *fl = f->out_fields;
    assert_int_equal(get(d, f->dlc, fl[LANDD_FIELD_LAND_STATE_LANDED].bits), 1u);
    assert_int_equal(get(d, f->dlc, fl[LANDD_FIELD_LAND_STATE_GROUND_CONTACT].bits), 0u);
    assert_int_equal(get(d, f->dlc, fl[LANDD_FIELD_LAND_STATE_DISARM_REQUEST].bits), 1u);
    assert_int_equal(get(d, f->dlc, fl[LANDD_FIELD_LAND_STATE_CONDITIONS].bits), out.conditions);
    assert_int_equal(get(d, f->dlc, fl[LANDD_FIELD_LAND_STATE_LOST_GROUPS].bits), 0xFFFFu);
    assert_int_equal(get(d, f->dlc, fl[LANDD_FIELD_LAND_STATE_COUNTER].bits), 200u);
    assert_int_equal(get(d, f->dlc, le(40, 16)), 0u); /* unused bits are zero */

    assert_int_equal(landd_frame_pack(LANDD_FRAME_NODE_STATUS, &out, &node, 0u, d), LANDD_CODEC_OK);
    const landd_out_field_t *ns = landd_frames[LANDD_FRAME_NODE_STATUS].out_fields;
    assert_int_equal(get(d, LANDD_FRAME_NODE_STATUS_DLC, ns[LANDD_FIELD_NODE_STATUS_REJECTED_DLC].bits), 1u);

    assert_int_equal(landd_pack_disarm(&out, &node, 7u, d), LANDD_CODEC_OK);
    const landd_out_field_t *ds = landd_frames[LANDD_FRAME_DISARM].out_fields;
    assert_int_equal(get(d, LANDD_FRAME_DISARM_DLC, ds[LANDD_FIELD_DISARM_REASON].bits), 1u); /* const.1 */
    assert_int_equal(get(d, LANDD_FRAME_DISARM_DLC, ds[LANDD_FIELD_DISARM_COUNTER].bits), 7u);

    uint32_t *up = landd_node_counter(&node, LANDD_NODE_UPTIME_S);
    assert_non_null(up);
    *up = 123456u;
    assert_int_equal(landd_pack_node_health(&out, &node, 0u, d), LANDD_CODEC_OK);
    const landd_out_field_t *nh = landd_frames[LANDD_FRAME_NODE_HEALTH].out_fields;
    assert_int_equal(get(d, LANDD_FRAME_NODE_HEALTH_DLC, nh[LANDD_FIELD_NODE_HEALTH_UPTIME].bits), 123456u);
}

/* Every input frame: min, max and mid of every signal survive pack -> unpack within half a step. */
static void round_trip(unsigned frame, int which)
{
    const landd_frame_info_t *f = &landd_frames[frame];
    float in[LANDD_FRAMES_MAX_VALUES] = {0}, out[LANDD_FRAMES_MAX_VALUES] = {0};
    for (unsigned k = 0; k < f->n_fields; k++) {
        const landd_field_t *fl = &f->fields[k];
        const float mid = fl->integral ? floorf((fl->min + fl->max) / 2.0f) : (fl->min + fl->max) / 2.0f;
        in[k] = (which == 0) ? fl->min : (which == 1) ? fl->max : mid;
    }
    uint8_t d[LANDD_FRAMES_MAX_DLC];
    landd_field_faults_t bad = {1u, 1u};
    assert_int_equal(landd_frame_pack_input(frame, in, d), LANDD_CODEC_OK);
    assert_int_equal(landd_frame_unpack(frame, d, f->dlc, out, &bad), LANDD_CODEC_OK);
    assert_int_equal(bad.not_available | bad.out_of_range, 0u);
    for (unsigned k = 0; k < f->n_fields; k++) {
        const landd_field_t *fl = &f->fields[k];
        assert_float_equal(out[k], in[k], fabsf(fl->scale) / 2.0f + 1e-6f);
        assert_true((out[k] >= fl->min) && (out[k] <= fl->max));
    }
    /* ... and the core takes every value as decoded */
    landd_inputs_t inputs;
    uint64_t rejected = 1u;
    landd_inputs_clear(&inputs);
    assert_int_equal(landd_inputs_write(&inputs, &landd_spec, (unsigned)f->group, 0u, out, f->n_fields, &rejected),
                     LANDD_OK);
    assert_int_equal(rejected, 0u);
}

static void test_round_trip_every_input_frame(void **state)
{
    (void)state;
    unsigned inputs = 0;
    for (unsigned i = 0; i < LANDD_N_FRAMES; i++) {
        if (landd_frames[i].direction != (uint8_t)LANDD_DIR_IN) {
            continue;
        }
        inputs++;
        for (int which = 0; which < 3; which++) {
            round_trip(i, which);
        }
    }
    assert_true(inputs > 0u);
}

/* The tables agree with the core's: an input frame's fields are its group's signals in order. */
static void test_tables_match_groups(void **state)
{
    (void)state;
    for (unsigned i = 0; i < LANDD_N_FRAMES; i++) {
        const landd_frame_info_t *f = &landd_frames[i];
        if (f->direction != (uint8_t)LANDD_DIR_IN) {
            continue;
        }
        const landd_group_info_t *g = &landd_spec.groups[f->group];
        assert_int_equal(f->n_fields, g->count);
        for (unsigned k = 0; k < f->n_fields; k++) {
            const landd_signal_info_t *s = &landd_spec.signals[g->first + k];
            assert_string_equal(f->fields[k].name, s->name);
            assert_float_equal(f->fields[k].min, s->min, 0.0f);
            assert_float_equal(f->fields[k].max, s->max, 0.0f);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_little_endian_get),
        cmocka_unit_test(test_big_endian_get),
        cmocka_unit_test(test_put_both_orders_round_trip),
        cmocka_unit_test(test_put_keeps_neighbours_and_wraps),
        cmocka_unit_test(test_fit_rejects_fields_outside_payload),
        cmocka_unit_test(test_sign_extension),
        cmocka_unit_test(test_saturation),
        cmocka_unit_test(test_scale_offset),
        cmocka_unit_test(test_decode_keeps_extremes_in_range),
        cmocka_unit_test(test_decode_widest_fields_as_64_bit_arithmetic),
        cmocka_unit_test(test_encode_rejects),
        cmocka_unit_test(test_decode_invalid_and_out_of_range_are_nan),
        cmocka_unit_test(test_unpack_says_why_each_field_is_unusable),
        cmocka_unit_test(test_wrong_dlc_rejected),
        cmocka_unit_test(test_direction_and_arguments),
        cmocka_unit_test(test_lookup),
        cmocka_unit_test(test_pack_outputs_wrap_and_saturate),
        cmocka_unit_test(test_round_trip_every_input_frame),
        cmocka_unit_test(test_tables_match_groups),
    };
    return cmocka_run_group_tests_name("codec", tests, NULL, NULL);
}
