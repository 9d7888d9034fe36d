/* Robertson's chemical kinetics, a classic stiff system (Model Exchange only):
 *   y1' = -0.04 y1 + 1e4 y2 y3,  y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2^2,  y3' = 3e7 y2^2,
 * from y = (1, 0, 0).
 *
 * Real vr: 0..2 y1..y3, 3..5 their derivatives.
 */
#define MODEL_GUID "{9a4f7d2c-5e61-4c8b-b1d3-robertson001}"
#define NX 3
#define NZ 0
#define NR 6
#define NI 0
#define NB 0
#define NS 0
#define STATE_VRS {0, 1, 2}
#define DER_VRS {3, 4, 5}
#include "fmi2_model.h"

static void model_start(Model *m) {
    m->r[0] = 1.0;
    m->r[1] = 0.0;
    m->r[2] = 0.0;
}
static void model_derivatives(Model *m) {
    double y1 = m->r[0], y2 = m->r[1], y3 = m->r[2];
    m->r[3] = -0.04 * y1 + 1e4 * y2 * y3;
    m->r[4] = 0.04 * y1 - 1e4 * y2 * y3 - 3e7 * y2 * y2;
    m->r[5] = 3e7 * y2 * y2;
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    (void)m; (void)terminate; (void)next_defined; (void)next_time;
    *changed = 0;
}
