/* MountainCarContinuous-v0 policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * Rules (dtcc policy DSL):
 *
 *     if velocity > 0.0 then
 *         slot(1)
 *     else if position < -0.85 then
 *         slot(2)
 *     else
 *         slot(0)
 *
 * Metrics: test mean ± std 93.7 ± —; test episodes —; solved share —; solved —; train mean
 * —; complexity M 35.6; splits 2; depth 2; leaves 3.
 */
#include "policy.h"

const double policy_ACTION_TABLE[POLICY_N_ACTIONS][POLICY_N_OUTPUTS] = {
    {-1.0, 0.0},
    {1.0, 0.5},
    {0.25, -0.0},
};

void policy_act(const double obs[POLICY_N_INPUTS], double out[POLICY_N_OUTPUTS])
{
    const double position = obs[0]; /* car position p [m] */
    const double velocity = obs[1]; /* car velocity v [m/s] */
    if (velocity > 0.0) {
        out[0] = 1.0;
        out[1] = 0.5;
        return; /* slot 1 */
    } else if (position < -0.85) {
        out[0] = 0.25;
        out[1] = -0.0;
        return; /* slot 2 */
    } else {
        out[0] = -1.0;
        out[1] = 0.0;
        return; /* slot 0 */
    }
}
