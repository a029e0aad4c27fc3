/* evil * / """ \ task policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * C99, no heap, no mutable state: policy_act is reentrant and safe in interrupts.
 * Build without -ffast-math and keep -ffp-contract=off (the ISO C default) so every
 * comparison sees the same doubles as dtcc's reference interpreter.
 * NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch of
 * every test it reaches ('!=' is the IEEE exception and is true).
 *
 * Inputs, obs[i]:
 *   0 speed: speed """ * / \ |*_<b> [m/s * / ? ?=], -1.0 .. 1.0
 *   1 load: load # `x` [kg], 0.0 .. 2.0
 */
#ifndef DTCC_POLICY_H
#define DTCC_POLICY_H

#ifdef __cplusplus
extern "C" {
#endif

#define POLICY_N_INPUTS 2
#define POLICY_N_ACTIONS 2

/* Action names; policy_act returns an index into this array. */
extern const char *const policy_ACTION_NAMES[POLICY_N_ACTIONS];

/* The action for one raw observation. */
int policy_act(const double obs[POLICY_N_INPUTS]);

#ifdef __cplusplus
}
#endif

#endif /* DTCC_POLICY_H */
