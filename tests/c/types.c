/* Every FMI 2.0 variable type as an input, an output and a parameter (Co-Simulation):
 *   y = (enable ? gain * u * factor(mode) : 0) + n     factor: Off 0, Scale 1, Double 2
 *   count = offset + round(10 t),  positive = (y > 0) xor invert,
 *   tag = prefix ":" label,  mode_out = mode.
 *
 * Real vr: 0 u, 1 y, 2 gain. Integer vr: 0 n, 1 count, 2 offset, 3 mode, 4 mode_out.
 * Boolean vr: 0 enable, 1 positive, 2 invert. String vr: 0 label, 1 tag, 2 prefix.
 */
#define MODEL_GUID "{e2b1d6f0-4c3a-4e9d-a7f5-types0000001}"
#define NX 0
#define NZ 0
#define NR 3
#define NI 5
#define NB 3
#define NS 3
#define STATE_VRS {0}
#define DER_VRS {0}
#define CS_STEP 0.01
#include "fmi2_model.h"

static void model_start(Model *m) {
    m->r[0] = 0.0;
    m->r[2] = 2.0;
    m->i[0] = 0;
    m->i[2] = 10;
    m->i[3] = 2;
    m->b[0] = 1;
    m->b[2] = 0;
    strcpy(m->s[0], "a");
    strcpy(m->s[2], "p");
}
static void model_derivatives(Model *m) {
    int mode = m->i[3];
    double factor = mode == 1 ? 0.0 : mode == 2 ? 1.0 : 2.0;
    m->r[1] = (m->b[0] ? m->r[2] * m->r[0] * factor : 0.0) + m->i[0];
    m->i[1] = m->i[2] + (int)floor(10.0 * m->time + 0.5);
    m->i[4] = mode;
    m->b[1] = (m->r[1] > 0) != (m->b[2] != 0);
    snprintf(m->s[1], sizeof m->s[1], "%.20s:%.20s", m->s[2], m->s[0]);
}
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    (void)m; (void)terminate; (void)next_defined; (void)next_time;
    *changed = 0;
}
