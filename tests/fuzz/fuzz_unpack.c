/*
 * libFuzzer target: every input frame's unpacker (gen/landd_frames.c over
 * runtime/core/landd_codec.c) fed arbitrary payloads of arbitrary length.
 * Input: byte 0 picks the frame (any of the spec's frames, outputs included), byte 1
 * the length, the rest is the payload.
 * Invariants, beyond "no crash": a wrong length decodes nothing; a value is NaN exactly
 * when its bit is in the bad mask; every good value is finite, inside the spec's range
 * and whole for bool/enum fields; a fully good frame packs back and unpacks to the very
 * same values (decoding is a function of the signal bits alone).
 */
#include <stdlib.h>

#include "fuzz_input.h"
#include "landd_frames.h"

#define check(cond) ((cond) ? (void)0 : abort())

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_in_t in = {data, size};
    const unsigned frame = take_u8(&in) % LANDD_N_FRAMES;
    const uint8_t len = (uint8_t)(take_u8(&in) % (LANDD_CODEC_MAX_LEN + 1u));
    uint8_t payload[LANDD_CODEC_MAX_LEN] = {0};
    take_bytes(&in, payload, len);

    const landd_frame_info_t *fi = &landd_frames[frame];
    float values[LANDD_CODEC_MAX_FIELDS];
    for (unsigned k = 0; k < LANDD_CODEC_MAX_FIELDS; k++) {
        values[k] = 12345.0f; /* a canary: what the decoder must not leave behind */
    }
    landd_field_faults_t why = {~0ULL, ~0ULL};
    const landd_codec_status_t st = landd_frame_unpack(frame, payload, len, values, &why);
    const uint64_t bad = why.not_available | why.out_of_range;
    check((why.not_available & why.out_of_range) == 0u); /* one reason per field */
    if (fi->direction != (uint8_t)LANDD_DIR_IN) {
        check(st == LANDD_CODEC_ERR_DIRECTION);
        return 0;
    }
    if (len != fi->dlc) {
        check(st == LANDD_CODEC_ERR_DLC);
        check(bad == 0u);
        return 0;
    }
    check((st == LANDD_CODEC_OK) || (st == LANDD_CODEC_SOME_BAD));
    check((bad == 0u) == (st == LANDD_CODEC_OK));
    check((fi->n_fields >= 64u) || ((bad >> fi->n_fields) == 0u));
    for (unsigned k = 0; k < fi->n_fields; k++) {
        const landd_field_t *f = &fi->fields[k];
        const float v = values[k];
        const int is_bad = (bad & LANDD_BIT(k)) != 0u;
        check(is_bad == isnan(v));
        if ((why.not_available & LANDD_BIT(k)) != 0u) {
            check(f->has_invalid); /* "not available" only where the field has an invalid_raw */
        }
        if (!is_bad) {
            check(isfinite(v) && (v >= f->min) && (v <= f->max));
            check(!f->integral || (floorf(v) == v));
        }
    }
    if (st == LANDD_CODEC_OK) {
        uint8_t again[LANDD_CODEC_MAX_LEN] = {0};
        check(landd_frame_pack_input(frame, values, again) == LANDD_CODEC_OK);
        float values2[LANDD_CODEC_MAX_FIELDS];
        landd_field_faults_t why2 = {~0ULL, ~0ULL};
        check(landd_frame_unpack(frame, again, len, values2, &why2) == LANDD_CODEC_OK);
        check((why2.not_available | why2.out_of_range) == 0u);
        check(memcmp(values, values2, sizeof(float) * fi->n_fields) == 0);
    }
    return 0;
}
