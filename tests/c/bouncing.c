/* A bouncing ball, Model Exchange only: h' = v, v' = -g, and at h = 0 (falling) the
 * state event v := -e v. Below a speed of 0.1 m/s the ball rests. The discrete outputs
 * "bounces" and "t_bounce" count the bounces and keep the time of the last one, as the
 * FMU saw it.
 *
 * Real vr: 0 h, 1 der(h), 2 v, 3 der(v), 4 g, 5 e, 6 t_bounce. Integer vr: 0 bounces.
 */
#define MODEL_GUID "{5b0e3c63-bb35-4b44-9f3a-bouncing0001}"
#define NX 2
#define NZ 1
#define NR 7
#define NI 1
#define NB 1
#define NS 0
#define STATE_VRS {0, 2}
#define DER_VRS {1, 3}
#ifdef FMI3
#include "fmi3_model.h"
#else
#include "fmi2_model.h"
#endif

static void model_start(Model *m) {
    m->r[0] = 1.0;
    m->r[2] = 0.0;
    m->r[4] = 9.81;
    m->r[5] = 0.7;
    m->r[6] = 0.0;
    m->i[0] = 0;
    m->b[0] = 0; /* resting */
}
static void model_derivatives(Model *m) {
    m->r[1] = m->b[0] ? 0.0 : m->r[2];
    m->r[3] = m->b[0] ? 0.0 : -m->r[4];
}
static void model_indicators(Model *m, double *z) { z[0] = m->b[0] ? 1.0 : m->r[0]; }
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    (void)terminate; (void)next_defined; (void)next_time;
    *changed = 0;
    if (!m->b[0] && m->r[0] <= 0 && m->r[2] < 0) {
        m->r[0] = 0.0;
        m->r[2] = -m->r[5] * m->r[2];
        m->r[6] = m->time;
        m->i[0] += 1;
        if (m->r[2] < 0.1) {
            m->r[2] = 0.0;
            m->b[0] = 1;
        }
        *changed = 1;
    }
}
