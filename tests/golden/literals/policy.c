/* literals policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * Rules (dtcc policy DSL):
 *
 *     if u0 < 0.30000000000000004 then
 *         action(1)
 *     else if u1 >= -0.0 then
 *         action(0)
 *     else if u2 * 1.7976931348623157e+308 < 5e-324 then
 *         action(2)
 *     else if u0 - u1 <= 2.2250738585072014e-308 then
 *         action(1)
 *     else if u2 / 3.0 == 1e-05 then
 *         action(0)
 *     else
 *         action(1)
 *
 * Metrics: test mean ± std —; test episodes —; solved share —; solved —; train mean —;
 * complexity M 91.7; splits 5; depth 5; leaves 6.
 */
#include "policy.h"

const char *const policy_ACTION_NAMES[POLICY_N_ACTIONS] = {
    "low",
    "mid",
    "high",
};

int policy_act(const double obs[POLICY_N_INPUTS])
{
    const double u0 = obs[0]; /* signal 0 s0 [V] */
    const double u1 = obs[1]; /* signal 1 s1 [V] */
    const double u2 = obs[2]; /* signal 2 s2 [V] */
    if (u0 < 0.30000000000000004) {
        return 1; /* mid */
    } else if (u1 >= -0.0) {
        return 0; /* low */
    } else if (u2 * 1.7976931348623157e+308 < 5e-324) {
        return 2; /* high */
    } else if (u0 - u1 <= 2.2250738585072014e-308) {
        return 1; /* mid */
    } else if (u2 / 3.0 == 1e-05) {
        return 0; /* low */
    } else {
        return 1; /* mid */
    }
}
