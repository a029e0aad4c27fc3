/* MountainCarContinuous-v0 policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * C99, no heap, no mutable state: policy_act is reentrant and safe in interrupts.
 * Build without -ffast-math and keep -ffp-contract=off (the ISO C default) so every
 * comparison sees the same doubles as dtcc's reference interpreter.
 * NaN inputs: a comparison with NaN is false (IEEE), so NaN takes the else branch of
 * every test it reaches ('!=' is the IEEE exception and is true).
 *
 * Inputs, obs[i]:
 *   0 position: car position p [m], -1.2 .. 0.6
 *   1 velocity: car velocity v [m/s], -0.07 .. 0.07
 */
#ifndef DTCC_POLICY_H
#define DTCC_POLICY_H

#ifdef __cplusplus
extern "C" {
#endif

#define POLICY_N_INPUTS 2
#define POLICY_N_ACTIONS 3
#define POLICY_N_OUTPUTS 2

/* The evolved continuous actions; policy_act writes one row into out. */
extern const double policy_ACTION_TABLE[POLICY_N_ACTIONS][POLICY_N_OUTPUTS];

/* Writes the action for one raw observation into out. */
void policy_act(const double obs[POLICY_N_INPUTS], double out[POLICY_N_OUTPUTS]);

#ifdef __cplusplus
}
#endif

#endif /* DTCC_POLICY_H */
