/* toy-regression policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * Rules (dtcc policy DSL):
 *
 *     if a - -b < 2.5 then
 *         value(1.5)
 *     else if min(a, b) >= 0.0 then
 *         value(-3.0)
 *     else
 *         value(0.30000000000000004)
 *
 * Metrics: test MSE —; test rows —; training score (search objective) —; complexity M 46;
 * splits 2; depth 2; leaves 3.
 */
#include "policy.h"


/* Minimum as b < a ? b : a, the same choice for NaN as every dtcc target (not fmin). */
static double dtcc_min(double a, double b)
{
    return b < a ? b : a;
}

double policy_predict(const double x[POLICY_N_INPUTS])
{
    const double a = x[0]; /* a */
    const double b = x[1]; /* b */
    if (a - -b < 2.5) {
        return 1.5;
    } else if (dtcc_min(a, b) >= 0.0) {
        return -3.0;
    } else {
        return 0.30000000000000004;
    }
}
