/* A stair: the integer "counter" starts at 1 and steps up by one at every time event
 * t = 1, 2, 3, ...; "y" is the counter as a Real. When the counter reaches the parameter
 * "stop_at", the FMU asks to end the simulation. Model Exchange and Co-Simulation.
 * Each step takes two rounds of the event iteration: the first marks it, the second
 * counts it.
 *
 * With -DSTEP_EVENTS there are no time events: the state x integrates 1, and after an
 * integrator step that took x past the next whole number, fmi2CompletedIntegratorStep
 * asks for Event Mode (a step event), where the counter steps.
 *
 * Real vr: 0 y, 1 x, 2 der(x). Integer vr: 0 counter, 1 stop_at.
 */
#define MODEL_GUID "{0d1c9a1e-73b2-4f0a-8e1e-stair0000001}"
#define NX 1
#define NZ 0
#define NR 3
#define NI 2
#define NB 1
#define NS 0
#define STATE_VRS {1}
#define DER_VRS {2}
#define CS_STEP 0.1
#ifdef STEP_EVENTS
#define MODEL_STEP_EVENT
#endif
#ifdef FMI3
#include "fmi3_model.h"
#else
#include "fmi2_model.h"
#endif

/* b[0]: a step marked by the first round of the event iteration. */
static void model_start(Model *m) {
    m->i[0] = 1;
    m->i[1] = 1000;
    m->r[0] = 1.0;
    m->r[1] = 0.0;
    m->b[0] = 0;
#ifdef STEP_EVENTS
    m->next_defined = 0;
#else
    m->next_defined = 1;
#endif
    m->next_time = 1.0;
}
static void model_derivatives(Model *m) {
    m->r[0] = m->i[0];
#ifdef STEP_EVENTS
    m->r[2] = 1.0;
#else
    m->r[2] = 0.0;
#endif
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
#ifdef STEP_EVENTS
static int model_step_event(Model *m) { return m->r[1] >= m->next_time; }
#define DUE(m) ((m)->r[1] >= (m)->next_time)
#else
#define DUE(m) ((m)->time >= (m)->next_time - 1e-9)
#endif
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    *changed = 0;
    if (m->b[0]) {
        m->b[0] = 0;
        m->i[0] += 1;
        m->next_time += 1.0;
    } else if (DUE(m)) {
        m->b[0] = 1;
        m->again = 1;
    }
    *terminate = m->i[0] >= m->i[1];
#ifdef STEP_EVENTS
    *next_defined = 0;
#else
    *next_defined = 1;
#endif
    *next_time = m->next_time;
}
