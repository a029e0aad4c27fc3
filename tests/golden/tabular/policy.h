/* breast_cancer:target policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * C99, no heap, no mutable state: policy_predict is reentrant and safe in interrupts.
 * Build without -ffast-math and keep -ffp-contract=off (the ISO C default) so every
 * comparison sees the same doubles as dtcc's reference interpreter.
 * NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch of
 * every test it reaches ('!=' is the IEEE exception and is true).
 *
 * Inputs, x[i]:
 *   0 worst_radius: worst radius, 7.93 .. 36.04
 *   1 mean_texture: mean texture, 9.71 .. 39.28
 *   2 worst_concave_points: worst concave points, 0.0 .. 0.291
 */
#ifndef DTCC_POLICY_H
#define DTCC_POLICY_H

#ifdef __cplusplus
extern "C" {
#endif

#define POLICY_N_INPUTS 3
#define POLICY_N_CLASSES 2

/* Class labels; policy_predict returns an index into this array. */
extern const char *const policy_CLASS_NAMES[POLICY_N_CLASSES];

/* The predicted class of one row of raw feature values. */
int policy_predict(const double x[POLICY_N_INPUTS]);

#ifdef __cplusplus
}
#endif

#endif /* DTCC_POLICY_H */
