/* A small FMI 2.0 Model Exchange and Co-Simulation frame for the C test FMUs, written
 * as another tool's export would be, independent of the Rust export layer.
 *
 * A model file defines, before including this header:
 *   MODEL_GUID       the GUID string of its modelDescription.xml
 *   NX, NZ           continuous states and event indicators (NX, NZ >= 1 in arrays)
 *   NR, NI, NB, NS   Real, Integer (and Enumeration), Boolean and String variables;
 *                    value references index each type's own array
 *   STATE_VRS        the Real value references of the states, e.g. {0, 1}
 *   DER_VRS          the Real value references of their derivatives
 *   CS_STEP          the fixed internal step of Co-Simulation (forward Euler with
 *                    events), used only if the XML declares CoSimulation
 * and the functions
 *   void model_start(Model *m);                      start values (and fields below)
 *   void model_derivatives(Model *m);                set r[DER_VRS] from r[STATE_VRS]
 *   void model_indicators(Model *m, double *z);      event indicators
 *   void model_event(Model *m, int *states_changed, int *terminate,
 *                    int *next_defined, double *next_time);   one event round
 * Model has: double r[NR]; int i[NI]; int b[NB]; char s[NS][64]; double time; and
 *   again       set by model_event to ask for another round of the event iteration.
 * With MODEL_STEP_EVENT defined, the model also defines int model_step_event(Model *m):
 * fmi2CompletedIntegratorStep asks for Event Mode while it is nonzero.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_types.h"

typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;

#define AT_LEAST_ONE(n) ((n) > 0 ? (n) : 1)

typedef struct {
    fmi2CallbackFunctions cb;
    char name[64];
    double r[AT_LEAST_ONE(NR)];
    int i[AT_LEAST_ONE(NI)];
    int b[AT_LEAST_ONE(NB)];
    char s[AT_LEAST_ONE(NS)][64];
    double time;
    int next_defined;
    double next_time;
    int terminated;
    int again;
} Model;

static const unsigned state_vrs[AT_LEAST_ONE(NX)] = STATE_VRS;
static const unsigned der_vrs[AT_LEAST_ONE(NX)] = DER_VRS;

static void model_start(Model *m);
static void model_derivatives(Model *m);
static void model_indicators(Model *m, double *z);
static void model_event(Model *m, int *states_changed, int *terminate, int *next_defined, double *next_time);

static fmi2Status fail(Model *m, const char *what) {
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, fmi2Error, "logStatusError", "%s", what);
    return fmi2Error;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean log) {
    (void)res; (void)visible; (void)log; (void)type;
    if (guid == NULL || strcmp(guid, MODEL_GUID) != 0) return NULL;
    Model *m = calloc(1, sizeof(Model));
    if (m == NULL) return NULL;
    m->cb = *cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    model_start(m);
    return m;
}
EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start, fmi2Boolean sd, fmi2Real stop) {
    (void)td; (void)tol; (void)sd; (void)stop;
    ((Model *)c)->time = start;
    return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Model *m = c;
    model_derivatives(m);
    return fmi2OK;
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Model *m = c;
    fmi2CallbackFunctions cb = m->cb;
    char name[64];
    memcpy(name, m->name, sizeof name);
    memset(m, 0, sizeof *m);
    m->cb = cb;
    memcpy(m->name, name, sizeof name);
    model_start(m);
    return fmi2OK;
}

#define CHECK_VR(vr, n) if ((vr) >= (unsigned)(n)) return fail(m, "unknown value reference")

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Model *m = c;
    model_derivatives(m);
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], NR); v[k] = m->r[vr[k]]; }
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Model *m = c;
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], NR); m->r[vr[k]] = v[k]; }
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Model *m = c;
    model_derivatives(m);
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], NI); v[k] = m->i[vr[k]]; }
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Model *m = c;
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], NI); m->i[vr[k]] = v[k]; }
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Model *m = c;
    model_derivatives(m);
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], NB); v[k] = m->b[vr[k]]; }
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Model *m = c;
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], NB); m->b[vr[k]] = v[k] != 0; }
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Model *m = c;
    model_derivatives(m);
    for (size_t k = 0; k < n; k++) { CHECK_VR(vr[k], NS); v[k] = m->s[vr[k]]; }
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    Model *m = c;
    for (size_t k = 0; k < n; k++) {
        CHECK_VR(vr[k], NS);
        if (v[k] == NULL) return fail(m, "NULL string");
        strncpy(m->s[vr[k]], v[k], sizeof m->s[0] - 1);
    }
    return fmi2OK;
}

/* Unsupported optional functions. */
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)s; (void)b; (void)n; return fail(c, "no FMU state"); }
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference a[], size_t na, const fmi2ValueReference b[], size_t nb, const fmi2Real dv[], fmi2Real df[]) {
    (void)a; (void)na; (void)b; (void)nb; (void)dv; (void)df;
    return fail(c, "no directional derivatives");
}

/* Model Exchange. */
EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    Model *m = c;
    int changed = 0, terminate = 0, next_defined = 0;
    double next_time = 0;
    m->again = 0;
    model_event(m, &changed, &terminate, &next_defined, &next_time);
    m->next_defined = next_defined;
    m->next_time = next_time;
    info->newDiscreteStatesNeeded = m->again;
    info->terminateSimulation = terminate;
    info->nominalsOfContinuousStatesChanged = 0;
    info->valuesOfContinuousStatesChanged = changed;
    info->nextEventTimeDefined = next_defined;
    info->nextEventTime = next_time;
    return fmi2OK;
}
EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }
#ifdef MODEL_STEP_EVENT
static int model_step_event(Model *m);
#endif
EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_prior, fmi2Boolean *enter, fmi2Boolean *terminate) {
    (void)no_prior;
#ifdef MODEL_STEP_EVENT
    *enter = model_step_event(c);
#else
    (void)c;
    *enter = 0;
#endif
    *terminate = 0;
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real t) { ((Model *)c)->time = t; return fmi2OK; }
EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    Model *m = c;
    if (n != NX) return fail(m, "wrong number of states");
    for (size_t k = 0; k < n; k++) m->r[state_vrs[k]] = x[k];
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    Model *m = c;
    if (n != NX) return fail(m, "wrong number of states");
    for (size_t k = 0; k < n; k++) x[k] = m->r[state_vrs[k]];
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    Model *m = c;
    if (n != NX) return fail(m, "wrong number of states");
    model_derivatives(m);
    for (size_t k = 0; k < n; k++) dx[k] = m->r[der_vrs[k]];
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    Model *m = c;
    double all[AT_LEAST_ONE(NZ)];
    if (n != NZ) return fail(m, "wrong number of event indicators");
    model_indicators(m, all);
    for (size_t k = 0; k < n; k++) z[k] = all[k];
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    (void)c;
    for (size_t k = 0; k < n; k++) x[k] = 1.0;
    return fmi2OK;
}

/* Co-Simulation: forward Euler at CS_STEP with events at the internal steps. */
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) { (void)vr; (void)n; (void)o; (void)v; return fail(c, "no input derivatives"); }
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { (void)vr; (void)n; (void)o; (void)v; return fail(c, "no output derivatives"); }
#ifdef CS_STEP
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Model *m = c;
    (void)no_prior;
    double end = t + h;
    m->time = t;
    while (m->time < end - 1e-12 * fabs(end)) {
        double dt = fmin(CS_STEP, end - m->time);
        if (m->next_defined && m->next_time > m->time && m->next_time < m->time + dt) dt = m->next_time - m->time;
        model_derivatives(m);
        for (int k = 0; k < NX; k++) m->r[state_vrs[k]] += dt * m->r[der_vrs[k]];
        m->time += dt;
        double z[AT_LEAST_ONE(NZ)];
        model_indicators(m, z);
        int fire = m->next_defined && m->time >= m->next_time - 1e-12 * fabs(m->next_time);
        for (int k = 0; k < NZ; k++) fire |= z[k] <= 0;
#ifdef MODEL_STEP_EVENT
        fire |= model_step_event(m);
#endif
        if (fire) {
            int changed = 0, terminate = 0, next_defined = 0, rounds = 0;
            double next_time = 0;
            do {
                m->again = 0;
                model_event(m, &changed, &terminate, &next_defined, &next_time);
            } while (m->again && ++rounds < 100);
            m->next_defined = next_defined;
            m->next_time = next_time;
            if (terminate) return fmi2Discard;
        }
    }
    m->time = end;
    return fmi2OK;
}
#endif
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return fail(c, "no cancel"); }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { (void)k; (void)v; return fail(c, "no status"); }
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) { (void)k; (void)v; return fail(c, "no status"); }
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { (void)k; (void)v; return fail(c, "no status"); }
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) { (void)k; (void)v; return fail(c, "no status"); }
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { (void)k; (void)v; return fail(c, "no status"); }
