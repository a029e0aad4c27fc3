/* CartPole-v1 policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * Rules (dtcc policy DSL; each name is its scaled input (x - low) / (high - low)):
 *
 *     if 0.1 * cart_position + -0.25 * cart_velocity + 0.8 * pole_angle + 0.35 * pole_velocity < 0.41 then
 *         action(0)
 *     else if 0.0 * cart_position + 0.5 * cart_velocity + -0.125 * pole_angle + 1.0 * pole_velocity > 0.75 then
 *         action(1)
 *     else
 *         action(0)
 *
 * Metrics: test mean ± std 499.1 ± 2.5; test episodes 100; solved share —; solved yes;
 * train mean —; complexity M 48.2; splits 2; depth 2; leaves 3.
 */
#include "policy.h"

const char *const policy_ACTION_NAMES[POLICY_N_ACTIONS] = {
    "push left",
    "push right",
};

int policy_act(const double obs[POLICY_N_INPUTS])
{
    const double cart_position = obs[0]; /* cart position x [m] */
    const double cart_position_scaled = (cart_position - -4.8) / 9.6; /* in [0, 1] */
    const double cart_velocity = obs[1]; /* cart velocity v [m/s] */
    const double cart_velocity_scaled = (cart_velocity - -10.0) / 20.0; /* in [0, 1] */
    const double pole_angle = obs[2]; /* pole angle θ [rad] */
    const double pole_angle_scaled = (pole_angle - -0.418) / 0.836; /* in [0, 1] */
    const double pole_velocity = obs[3]; /* pole angular velocity ω [rad/s] */
    const double pole_velocity_scaled = (pole_velocity - -10.0) / 20.0; /* in [0, 1] */
    if (0.1 * cart_position_scaled + -0.25 * cart_velocity_scaled + 0.8 * pole_angle_scaled + 0.35 * pole_velocity_scaled < 0.41) {
        return 0; /* push left */
    } else if (0.0 * cart_position_scaled + 0.5 * cart_velocity_scaled + -0.125 * pole_angle_scaled + 1.0 * pole_velocity_scaled > 0.75) {
        return 1; /* push right */
    } else {
        return 0; /* push left */
    }
}
