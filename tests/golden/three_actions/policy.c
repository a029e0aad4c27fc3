/* MountainCar-v0 policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * Rules (dtcc policy DSL):
 *
 *     if velocity < 1e-05 then
 *         if position / velocity <= -0.5 then
 *             action(2)
 *         else
 *             action(0)
 *     else if max(position, -0.0) != abs(velocity) then
 *         action(2)
 *     else
 *         action(1)
 *
 * Metrics: test mean ± std -110.3 ± 8.25; test episodes 1000; solved share —; solved —;
 * train mean —; complexity M 71.7; splits 3; depth 2; leaves 4.
 */
#include "policy.h"

#include <math.h>

const char *const policy_ACTION_NAMES[POLICY_N_ACTIONS] = {
    "push left",
    "no push",
    "push right",
};

/* Maximum as b > a ? b : a, the same choice for NaN as every dtcc target (not fmax). */
static double dtcc_max(double a, double b)
{
    return b > a ? b : a;
}

int policy_act(const double obs[POLICY_N_INPUTS])
{
    const double position = obs[0]; /* car position p [m] */
    const double velocity = obs[1]; /* car velocity v [m/s] */
    if (velocity < 1e-05) {
        if (position / velocity <= -0.5) {
            return 2; /* push right */
        } else {
            return 0; /* push left */
        }
    } else if (dtcc_max(position, -0.0) != fabs(velocity)) {
        return 2; /* push right */
    } else {
        return 1; /* no push */
    }
}
