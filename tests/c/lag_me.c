/* A first-order lag, Model Exchange only:  x' = (k u - x) / tau,  y = x.
 *
 * Real (FMI 3.0: Float64) vr: 0 u (input), 1 y (output, the state), 2 der(y), 3 k, 4 tau.
 * With FMI3 defined it is the FMI 3.0 form of the same model (lag_me3.xml).
 */
#define MODEL_GUID "{3f6a2b8e-91c4-4d57-a0e2-lagme0000001}"
#define NX 1
#define NZ 0
#define NR 5
#define NI 0
#define NB 0
#define NS 0
#define STATE_VRS {1}
#define DER_VRS {2}
#ifdef FMI3
#include "fmi3_model.h"
#else
#include "fmi2_model.h"
#endif

static void model_start(Model *m) {
    m->r[0] = 0.0;
    m->r[1] = 0.0;
    m->r[3] = 1.0;
    m->r[4] = 0.5;
}
static void model_derivatives(Model *m) { m->r[2] = (m->r[3] * m->r[0] - m->r[1]) / m->r[4]; }
static void model_indicators(Model *m, double *z) { (void)m; (void)z; }
static void model_event(Model *m, int *changed, int *terminate, int *next_defined, double *next_time) {
    (void)m; (void)terminate; (void)next_defined; (void)next_time;
    *changed = 0;
}
