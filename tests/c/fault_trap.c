/* A fault set with a trap, for the worst-case search: the degradation
 *   Gamma = (3 d1 - 2 d2 + d3 + 0.3)^2 + (xi - 1)^2
 * over |d_i| <= 1, |d1| + |d2| + |d3| <= 1.5 and d1 - d2 <= 0.9 has two local maxima,
 * both vertices of the set (Gamma is convex): (0.9, 0, 0.6), where the slope at d = 0
 * points, with 3.6^2 = 12.96, and the worst fault (-1, 0.5, 0), with 3.7^2 = 13.69.
 * One dummy state keeps it an ordinary Model Exchange FMU.
 *
 * Real vr: 0 x, 1 der(x), 2 xi, 3 d1, 4 d2, 5 d3, 6 degradation.
 */
#define MODEL_GUID "{5c1d7e2a-0b3f-4a69-9d18-faulttrap001}"
#define NX 1
#define NZ 0
#define NR 7
#define NI 0
#define NB 0
#define NS 0
#define STATE_VRS {0}
#define DER_VRS {1}
#include "fmi2_model.h"

static void model_start(Model *m) {
    for (int k = 0; k < NR; k++) m->r[k] = 0.0;
    m->r[2] = 2.0;
}
static void model_derivatives(Model *m) {
    double s = 3.0 * m->r[3] - 2.0 * m->r[4] + m->r[5] + 0.3;
    m->r[1] = 0.0;
    m->r[6] = s * s + (m->r[2] - 1.0) * (m->r[2] - 1.0);
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    (void)m; (void)terminate; (void)next_defined; (void)next_time;
    *changed = 0;
}
