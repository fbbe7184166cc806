/*
 * The input frames of spec/frames.yaml decoded by hand (no tables): the baseline of the
 * per-frame intake cost (bench/README.md, figure 6), as bench/mc_direct.c is the step's.
 * For each input frame it classifies by ID, checks the DLC, extracts and scales every field,
 * range-checks it and writes the sample into a landd_inputs_t with the core's semantics
 * (a frame with a bad field changes nothing; a "not available" value is accepted only where
 * the same frame marks its signal invalid; a signal whose validity flag is 0 is not good).
 * The shipped spec protects no input frame end to end, so there is no E2E check to write.
 * bench/m4/step_m4.c times it beside node_handle_frame on the same frames and fails the run
 * unless both give the same verdict and the same inputs on every frame.
 */
#ifndef INTAKE_DIRECT_H
#define INTAKE_DIRECT_H

#include "landd.h"
#include "node.h"

/* What node_handle_frame would answer for the frame (node_rx_t), and the sample in *in. */
node_rx_t intake_direct_frame(landd_inputs_t *in, const node_frame_t *f);

#endif /* INTAKE_DIRECT_H */
