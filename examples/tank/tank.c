/* A water tank with a pump, as another tool would export it: FMI 2.0 Model Exchange and
 * Co-Simulation in one library, on the small C frame of the test FMUs
 * (tests/c/fmi2_model.h). Torricelli outflow makes it nonlinear, and the pump saturates:
 *
 *   area * h' = pump * clamp(u, 0, 1) - outlet * sqrt(2 g h)
 *
 * Real vr: 0 u (input, pump command, 1), 1 h (output and state, level, m), 2 der(h),
 * 3 area (m2), 4 pump (m3/s at full command), 5 outlet (m2), 6 q_out (output, m3/s).
 */
#define MODEL_GUID "{e1d4c3a2-7b9f-4c1e-8a5d-tank00000001}"
#define NX 1
#define NZ 0
#define NR 7
#define NI 0
#define NB 0
#define NS 0
#define STATE_VRS {1}
#define DER_VRS {2}
#define CS_STEP 1e-3
#include "fmi2_model.h"

static void model_start(Model *m) {
    m->r[0] = 0.0;
    m->r[1] = 0.5;
    m->r[3] = 0.2;
    m->r[4] = 0.2;
    m->r[5] = 0.01;
}
static void model_derivatives(Model *m) {
    double u = fmin(fmax(m->r[0], 0.0), 1.0);
    double out = m->r[5] * sqrt(2.0 * 9.81 * fmax(m->r[1], 0.0));
    m->r[6] = out;
    m->r[2] = (m->r[4] * u - out) / m->r[3];
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    (void)m; (void)terminate; (void)next_defined; (void)next_time;
    *changed = 0;
}
