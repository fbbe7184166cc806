/* E2E protection (runtime/core/landd_e2e.c, AUTOSAR E2E Profile 1 style) under injected
 * faults: corruption of any single bit, repetition, loss, reordering, a frame protected
 * with another data ID, a counter never sent, a wrong length; the receiver's check
 * never changes its state, and a replayed frame is never accepted. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "landd_e2e.h"

/* An 8-byte frame: CRC in byte 0, counter in the low nibble of byte 1. */
static const landd_e2e_config_t CFG = {0x1234u, 8u, 0u, 1u, 0u, 2u};

static void frame(uint8_t counter, uint8_t fill, uint8_t out[8])
{
    for (unsigned i = 0; i < 8u; i++) {
        out[i] = (uint8_t)(fill + (uint8_t)(17u * i));
    }
    assert_int_equal(landd_e2e_protect(&CFG, counter, out), LANDD_E2E_OK);
}

/* Checks, asserts that the check left the state alone, then updates as a receiver does. */
static landd_e2e_status_t receive(landd_e2e_state_t *st, const uint8_t *data)
{
    const landd_e2e_state_t before = *st;
    const landd_e2e_status_t s = landd_e2e_check(&CFG, st, data, CFG.len);
    assert_memory_equal(&before, st, sizeof(before));
    landd_e2e_update(&CFG, st, data, s);
    return s;
}

static void crc8_sae_j1850_check_value(void **state)
{
    (void)state;
    /* The catalogued check value of CRC-8/SAE-J1850 over "123456789". */
    const uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    assert_int_equal(landd_crc8_j1850(0xFFu, text, sizeof(text)) ^ 0xFFu, 0x4Bu);
}

static void a_sequence_is_accepted_across_the_wrap(void **state)
{
    (void)state;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t f[8];
    frame(10u, 0x40u, f);
    assert_int_equal(receive(&st, f), LANDD_E2E_INITIAL);
    for (unsigned k = 11u; k < 40u; k++) { /* 11..14, 0..14, 0.. */
        frame((uint8_t)k, (uint8_t)k, f);
        assert_int_equal(f[1] & 0x0Fu, k % 15u);
        assert_int_equal(receive(&st, f), LANDD_E2E_OK);
    }
}

static void every_single_bit_error_is_caught(void **state)
{
    (void)state;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t f[8];
    frame(3u, 0x11u, f);
    assert_int_equal(receive(&st, f), LANDD_E2E_INITIAL);
    uint8_t next[8];
    frame(4u, 0x22u, next);
    for (unsigned byte = 0; byte < 8u; byte++) {
        for (unsigned bit = 0; bit < 8u; bit++) {
            uint8_t bad[8];
            memcpy(bad, next, sizeof(bad));
            bad[byte] ^= (uint8_t)(1u << bit);
            const landd_e2e_status_t s = receive(&st, bad);
            assert_false(landd_e2e_accepted(s));
            assert_int_equal(s, LANDD_E2E_WRONG_CRC);
        }
    }
    /* none of that moved the state: the good frame is still the next one */
    assert_int_equal(receive(&st, next), LANDD_E2E_OK);
}

static void a_repeated_frame_is_refused(void **state)
{
    (void)state;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t f[8];
    frame(0u, 1u, f);
    assert_int_equal(receive(&st, f), LANDD_E2E_INITIAL);
    frame(1u, 2u, f);
    assert_int_equal(receive(&st, f), LANDD_E2E_OK);
    for (unsigned i = 0; i < 5u; i++) {
        assert_int_equal(receive(&st, f), LANDD_E2E_REPEATED);
    }
    frame(2u, 3u, f);
    assert_int_equal(receive(&st, f), LANDD_E2E_OK);
}

/* landd_e2e_lost: the frames between the last accepted and this one, for an accepted
 * frame with frames lost, across the wrap too; 0 for every other status. */
static void lost_counts_the_missing_frames_only_when_some_were_lost(void **state)
{
    (void)state;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t f[8];
    frame(13u, 0u, f);
    landd_e2e_status_t s = landd_e2e_check(&CFG, &st, f, CFG.len);
    assert_int_equal(landd_e2e_lost(&CFG, &st, f, s), 0u); /* INITIAL */
    landd_e2e_update(&CFG, &st, f, s);
    frame(14u, 0u, f);
    s = landd_e2e_check(&CFG, &st, f, CFG.len);
    assert_int_equal(s, LANDD_E2E_OK);
    assert_int_equal(landd_e2e_lost(&CFG, &st, f, s), 0u);
    landd_e2e_update(&CFG, &st, f, s);
    frame(1u, 0u, f); /* 0 lost, across the wrap 14 -> 0 -> 1 */
    s = landd_e2e_check(&CFG, &st, f, CFG.len);
    assert_int_equal(s, LANDD_E2E_OK_SOME_LOST);
    assert_int_equal(landd_e2e_lost(&CFG, &st, f, s), 1u);
    frame(5u, 0u, f); /* beyond max_delta: refused, nothing counted as lost */
    s = landd_e2e_check(&CFG, &st, f, CFG.len);
    assert_int_equal(s, LANDD_E2E_WRONG_SEQUENCE);
    assert_int_equal(landd_e2e_lost(&CFG, &st, f, s), 0u);
    assert_int_equal(landd_e2e_lost(NULL, &st, f, LANDD_E2E_OK_SOME_LOST), 0u);
}

static void loss_within_max_delta_is_reported_beyond_it_refused_until_back_in_step(void **state)
{
    (void)state;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t f[8];
    frame(5u, 0u, f);
    assert_int_equal(receive(&st, f), LANDD_E2E_INITIAL);
    frame(7u, 0u, f); /* 6 lost: delta 2 = max_delta */
    assert_int_equal(receive(&st, f), LANDD_E2E_OK_SOME_LOST);
    /* 8, 9, 10 lost: the sender goes on from 11; refused until its counter is 1..2
     * after 7 again, one cycle on: 11, 12, 13, 14, 0, ..., 7 refused (12 frames), 8 in. */
    unsigned refused = 0;
    for (unsigned k = 11u; k < 11u + 15u; k++) {
        frame((uint8_t)k, 0u, f);
        const landd_e2e_status_t s = receive(&st, f);
        if (!landd_e2e_accepted(s)) {
            assert_true((s == LANDD_E2E_WRONG_SEQUENCE) || (s == LANDD_E2E_REPEATED));
            refused++;
            continue;
        }
        assert_int_equal(s, LANDD_E2E_OK);
        assert_int_equal(k % 15u, 8u);
        break;
    }
    assert_int_equal(refused, 12u);
    assert_true(refused <= 15u - CFG.max_delta);
}

static void a_reordered_frame_is_refused(void **state)
{
    (void)state;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t a[8], b[8], c[8];
    frame(0u, 9u, a);
    frame(1u, 9u, b);
    frame(2u, 9u, c);
    assert_int_equal(receive(&st, a), LANDD_E2E_INITIAL);
    assert_int_equal(receive(&st, c), LANDD_E2E_OK_SOME_LOST); /* b overtaken */
    assert_int_equal(receive(&st, b), LANDD_E2E_WRONG_SEQUENCE); /* late: backwards */
}

static void a_replayed_frame_is_never_accepted(void **state)
{
    (void)state;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t rec[15][8];
    for (unsigned k = 0; k < 15u; k++) {
        frame((uint8_t)k, (uint8_t)(3u * k), rec[k]);
    }
    for (unsigned k = 0; k < 13u; k++) {
        assert_true(landd_e2e_accepted(receive(&st, rec[k])));
    }
    /* The last 15 - max_delta = 13 accepted frames, replayed in any order, alone or as
     * the sequence they were (which a receiver that learnt from refused frames would
     * take up): all refused, and the live sequence then goes on untouched. */
    for (unsigned round = 0; round < 2u; round++) {
        for (unsigned k = 0; k < 13u; k++) {
            assert_false(landd_e2e_accepted(receive(&st, rec[round == 0u ? k : 12u - k])));
        }
    }
    assert_int_equal(receive(&st, rec[13]), LANDD_E2E_OK);
}

static void a_frame_of_another_data_id_is_refused(void **state)
{
    (void)state;
    landd_e2e_config_t other = CFG;
    other.data_id = 0x1235u;
    uint8_t f[8] = {0};
    assert_int_equal(landd_e2e_protect(&other, 0u, f), LANDD_E2E_OK);
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    assert_int_equal(receive(&st, f), LANDD_E2E_WRONG_CRC);
    assert_false(st.seen);
}

static void counter_15_and_wrong_lengths_are_refused(void **state)
{
    (void)state;
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    uint8_t f[8] = {0};
    f[1] = 0x0Fu;
    f[0] = landd_e2e_crc(&CFG, f); /* a good CRC over a counter never sent */
    assert_int_equal(receive(&st, f), LANDD_E2E_BAD_COUNTER);
    frame(0u, 0u, f);
    assert_int_equal(landd_e2e_check(&CFG, &st, f, 7u), LANDD_E2E_ERR_ARG);
    assert_int_equal(landd_e2e_check(&CFG, &st, NULL, 8u), LANDD_E2E_ERR_ARG);
    assert_int_equal(landd_e2e_check(NULL, &st, f, 8u), LANDD_E2E_ERR_ARG);
    landd_e2e_config_t bad = CFG;
    bad.counter_byte = bad.crc_byte;
    assert_int_equal(landd_e2e_protect(&bad, 0u, f), LANDD_E2E_ERR_ARG);
    bad = CFG;
    bad.max_delta = 0u;
    assert_int_equal(landd_e2e_check(&bad, &st, f, 8u), LANDD_E2E_ERR_ARG);
    assert_int_equal(receive(&st, f), LANDD_E2E_INITIAL);
}

static void high_nibble_counter_keeps_the_other_nibble(void **state)
{
    (void)state;
    const landd_e2e_config_t hi = {0x00FFu, 3u, 2u, 0u, 4u, 1u};
    uint8_t f[3] = {0x05u, 0xAAu, 0u};
    assert_int_equal(landd_e2e_protect(&hi, 9u, f), LANDD_E2E_OK);
    assert_int_equal(f[0], 0x95u);
    assert_int_equal(f[1], 0xAAu);
    landd_e2e_state_t st;
    landd_e2e_reset(&st);
    assert_int_equal(landd_e2e_check(&hi, &st, f, 3u), LANDD_E2E_INITIAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(crc8_sae_j1850_check_value),
        cmocka_unit_test(a_sequence_is_accepted_across_the_wrap),
        cmocka_unit_test(every_single_bit_error_is_caught),
        cmocka_unit_test(a_repeated_frame_is_refused),
        cmocka_unit_test(lost_counts_the_missing_frames_only_when_some_were_lost),
        cmocka_unit_test(loss_within_max_delta_is_reported_beyond_it_refused_until_back_in_step),
        cmocka_unit_test(a_reordered_frame_is_refused),
        cmocka_unit_test(a_replayed_frame_is_never_accepted),
        cmocka_unit_test(a_frame_of_another_data_id_is_refused),
        cmocka_unit_test(counter_15_and_wrong_lengths_are_refused),
        cmocka_unit_test(high_nibble_counter_keeps_the_other_nibble),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
