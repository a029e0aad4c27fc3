/* toy-regression policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * C99, no heap, no mutable state: policy_predict is reentrant and safe in interrupts.
 * Build without -ffast-math and keep -ffp-contract=off (the ISO C default) so every
 * comparison sees the same doubles as dtcc's reference interpreter.
 * NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch of
 * every test it reaches ('!=' is the IEEE exception and is true).
 *
 * Inputs, x[i]:
 *   0 a: a, -inf .. inf
 *   1 b: b, -inf .. inf
 */
#ifndef DTCC_POLICY_H
#define DTCC_POLICY_H

#ifdef __cplusplus
extern "C" {
#endif

#define POLICY_N_INPUTS 2

/* The predicted value for one row of raw feature values. */
double policy_predict(const double x[POLICY_N_INPUTS]);

#ifdef __cplusplus
}
#endif

#endif /* DTCC_POLICY_H */
