/* breast_cancer:target policy compiled by dtcc 0.1.0
 * Do not edit; recompile from the policy file.
 *
 * Rules (dtcc policy DSL; each name is its scaled input (x - low) / (high - low)):
 *
 *     if worst_radius < 0.32 then
 *         if worst_concave_points > mean_texture then
 *             action(1)
 *         else
 *             action(0)
 *     else
 *         action(1)
 *
 * Metrics: test accuracy 0.9211; test rows 114; training score (search objective) 0.9035;
 * complexity M 35.6; splits 2; depth 2; leaves 3.
 */
#include "policy.h"

const char *const policy_CLASS_NAMES[POLICY_N_CLASSES] = {
    "benign",
    "malignant",
};

int policy_predict(const double x[POLICY_N_INPUTS])
{
    const double worst_radius = x[0]; /* worst radius */
    const double worst_radius_scaled = (worst_radius - 7.93) / 28.11; /* in [0, 1] */
    const double mean_texture = x[1]; /* mean texture */
    const double mean_texture_scaled = (mean_texture - 9.71) / 29.57; /* in [0, 1] */
    const double worst_concave_points = x[2]; /* worst concave points */
    const double worst_concave_points_scaled = (worst_concave_points - 0.0) / 0.291; /* in [0, 1] */
    if (worst_radius_scaled < 0.32) {
        if (worst_concave_points_scaled > mean_texture_scaled) {
            return 1; /* malignant */
        } else {
            return 0; /* benign */
        }
    } else {
        return 1; /* malignant */
    }
}
