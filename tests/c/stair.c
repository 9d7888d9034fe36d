/* A stair: the integer "counter" starts at 1 and steps up by one at every time event
 * t = 1, 2, 3, ...; "y" is the counter as a Real. When the counter reaches the parameter
 * "stop_at", the FMU asks to end the simulation. Model Exchange and Co-Simulation.
 *
 * Real vr: 0 y, 1 x (a dummy state), 2 der(x). Integer vr: 0 counter, 1 stop_at.
 */
#define MODEL_GUID "{0d1c9a1e-73b2-4f0a-8e1e-stair0000001}"
#define NX 1
#define NZ 0
#define NR 3
#define NI 2
#define NB 0
#define NS 0
#define STATE_VRS {1}
#define DER_VRS {2}
#define CS_STEP 0.1
#include "fmi2_model.h"

static void model_start(Model *m) {
    m->i[0] = 1;
    m->i[1] = 1000;
    m->r[0] = 1.0;
    m->r[1] = 0.0;
    m->next_defined = 1;
    m->next_time = 1.0;
}
static void model_derivatives(Model *m) {
    m->r[0] = m->i[0];
    m->r[2] = 0.0;
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    *changed = 0;
    if (m->time >= m->next_time - 1e-9) {
        m->i[0] += 1;
        m->next_time += 1.0;
    }
    *terminate = m->i[0] >= m->i[1];
    *next_defined = 1;
    *next_time = m->next_time;
}
