/* evil * / """ \ task policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * Rules (dtcc policy DSL):
 *
 *     if speed > load then
 *         action(0)
 *     else
 *         action(1)
 *
 * Metrics: test mean ± std —; test episodes —; solved share —; solved —; train mean —;
 * complexity M 17.8; splits 1; depth 1; leaves 2.
 */
#include "policy.h"

const char *const policy_ACTION_NAMES[POLICY_N_ACTIONS] = {
    "say \"hi\"\\ */",
    "\316\270 <b>&amp; | x",
};

int policy_act(const double obs[POLICY_N_INPUTS])
{
    const double speed = obs[0]; /* speed """ * / \ |*_<b> [m/s * / ? ?=] */
    const double load = obs[1]; /* load # `x` [kg] */
    if (speed > load) {
        return 0; /* say "hi"\ * / */
    } else {
        return 1; /* θ <b>&amp; | x */
    }
}
