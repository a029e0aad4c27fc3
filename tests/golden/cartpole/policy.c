/* CartPole-v1 policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * Rules (dtcc policy DSL):
 *
 *     if pole_angle < 0.022 then
 *         if pole_velocity >= -0.3 then
 *             action(1)
 *         else
 *             action(0)
 *     else
 *         action(1)
 *
 * Metrics: test mean ± std 500 ± 0; test episodes 100; solved share 100 %; solved yes;
 * train mean 498.2; complexity M 35.6; splits 2; depth 2; leaves 3.
 */
#include "policy.h"

const char *const policy_ACTION_NAMES[POLICY_N_ACTIONS] = {
    "push left",
    "push right",
};

int policy_act(const double obs[POLICY_N_INPUTS])
{
    const double pole_angle = obs[2]; /* pole angle θ [rad] */
    const double pole_velocity = obs[3]; /* pole angular velocity ω [rad/s] */
    if (pole_angle < 0.022) {
        if (pole_velocity >= -0.3) {
            return 1; /* push right */
        } else {
            return 0; /* push left */
        }
    } else {
        return 1; /* push right */
    }
}
