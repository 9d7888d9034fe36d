/* A small FMI 3.0 Model Exchange and Co-Simulation frame for the C test FMUs, with the
 * same model interface as fmi2_model.h (a model file includes one or the other), written
 * as another tool's export would be.
 *
 * FMI 3.0 value references are unique across types; here Float64 vr k is r[k]
 * (k < 1000), Int32 vr 1000 + k is i[k], Boolean vr 2000 + k is b[k], String vr 3000 + k
 * is s[k]. A model with other types or arrays also defines
 *   NXF, NXI, NXB          sizes of double xf[], long long xi[] and Binary xb[]
 *   EXTRA                  a table {vr, type, n, offset} of those variables, e.g.
 *                          {{10, T_FLOAT32, 1, 0}, {40, T_FLOAT64, 3, 2}}
 * Float32 and Float64 arrays live in xf, the integer types and Enumerations in xi,
 * Binary in xb. Arrays of Float64 and Int32 may also be EXTRA entries.
 */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef void *fmi3FMUState;
typedef unsigned int fmi3ValueReference;
typedef bool fmi3Boolean;
typedef const char *fmi3String;
typedef const uint8_t *fmi3Binary;
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

#define EXPORT __attribute__((visibility("default")))
#define AT_LEAST_ONE(n) ((n) > 0 ? (n) : 1)

enum { T_FLOAT32, T_FLOAT64, T_INT8, T_UINT8, T_INT16, T_UINT16, T_INT32, T_UINT32, T_INT64, T_UINT64, T_BINARY };

typedef struct {
    unsigned vr;
    int type;
    size_t n;
    size_t offset;
} Extra;

#ifndef NXF
#define NXF 0
#endif
#ifndef NXI
#define NXI 0
#endif
#ifndef NXB
#define NXB 0
#endif

typedef struct {
    uint8_t bytes[32];
    size_t size;
} Bytes;

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    char name[64];
    double r[AT_LEAST_ONE(NR)];
    int i[AT_LEAST_ONE(NI)];
    int b[AT_LEAST_ONE(NB)];
    char s[AT_LEAST_ONE(NS)][64];
    double xf[AT_LEAST_ONE(NXF)];
    long long xi[AT_LEAST_ONE(NXI)];
    Bytes xb[AT_LEAST_ONE(NXB)];
    double time;
    int next_defined;
    double next_time;
    int again;
    /* Set by fmi3EnterInitializationMode: before it, FMI 3.0 allows no getter. */
    int awake;
} Model;

static const unsigned state_vrs[AT_LEAST_ONE(NX)] = STATE_VRS;
static const unsigned der_vrs[AT_LEAST_ONE(NX)] = DER_VRS;
#ifdef EXTRA
static const Extra extras[] = EXTRA;
#define NEXTRA (sizeof extras / sizeof extras[0])
#else
static const Extra extras[1] = {{0xffffffffu, -1, 0, 0}};
#define NEXTRA 0
#endif

static void model_start(Model *m);
static void model_derivatives(Model *m);
static void model_indicators(Model *m, double *z);
static void model_event(Model *m, int *states_changed, int *terminate, int *next_defined, double *next_time);

static fmi3Status fail(Model *m, const char *what) {
    if (m->log) m->log(m->env, fmi3Error, "logStatusError", what);
    return fmi3Error;
}

static const Extra *extra(unsigned vr, int type) {
    for (size_t k = 0; k < NEXTRA; k++)
        if (extras[k].vr == vr && extras[k].type == type) return &extras[k];
    return NULL;
}

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }
EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi3OK;
}

static fmi3Instance instantiate(fmi3String name, fmi3String token, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    if (token == NULL || strcmp(token, MODEL_GUID) != 0) return NULL;
    Model *m = calloc(1, sizeof(Model));
    if (m == NULL) return NULL;
    m->env = env;
    m->log = log;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    model_start(m);
    return m;
}
EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String res, fmi3Boolean visible,
                                                 fmi3Boolean log_on, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    (void)res; (void)visible; (void)log_on;
    return instantiate(name, token, env, log);
}
EXPORT fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res, fmi3Boolean visible,
                                                fmi3Boolean log_on, fmi3Boolean event_mode, fmi3Boolean early,
                                                const fmi3ValueReference req[], size_t nreq, fmi3InstanceEnvironment env,
                                                fmi3LogMessageCallback log, void *intermediate) {
    (void)res; (void)visible; (void)log_on; (void)event_mode; (void)early; (void)req; (void)nreq; (void)intermediate;
    return instantiate(name, token, env, log);
}
EXPORT fmi3Instance fmi3InstantiateScheduledExecution(void) { return NULL; }
EXPORT void fmi3FreeInstance(fmi3Instance c) { free(c); }
EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean td, double tol, double start, fmi3Boolean sd, double stop) {
    (void)td; (void)tol; (void)sd; (void)stop;
    ((Model *)c)->time = start;
    ((Model *)c)->awake = 1;
    return fmi3OK;
}
EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    model_derivatives(c);
    return fmi3OK;
}
EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance c) { (void)c; return fmi3OK; }
EXPORT fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }
EXPORT fmi3Status fmi3Reset(fmi3Instance c) {
    Model *m = c;
    fmi3InstanceEnvironment env = m->env;
    fmi3LogMessageCallback log = m->log;
    char name[64];
    memcpy(name, m->name, sizeof name);
    memset(m, 0, sizeof *m);
    m->env = env;
    m->log = log;
    memcpy(m->name, name, sizeof name);
    model_start(m);
    return fmi3OK;
}

/* Copies the values of `nvr` EXTRA variables of `TYPE` between `v` and the model's
 * `STORE`, in the standard's order (every element of the first variable, then the next). */
#define TRANSFER(TYPE, STORE, COPY)                                                                \
    Model *m = c;                                                                                  \
    size_t at = 0;                                                                                 \
    for (size_t k = 0; k < nvr; k++) {                                                             \
        const Extra *e = extra(vr[k], TYPE);                                                       \
        if (e == NULL) return fail(m, "unknown value reference");                                  \
        if (at + e->n > nv) return fail(m, "too few values");                                      \
        for (size_t j = 0; j < e->n; j++, at++) COPY;                                              \
    }                                                                                              \
    return at == nv ? fmi3OK : fail(m, "wrong number of values")

#define TYPED(Name, T, TYPE, STORE)                                                                                   \
    EXPORT fmi3Status fmi3Get##Name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, T v[], size_t nv) {        \
        if (!((Model *)c)->awake) return fail(c, "a getter called before fmi3EnterInitializationMode");               \
        model_derivatives(c);                                                                                         \
        TRANSFER(TYPE, STORE, v[at] = (T)m->STORE[e->offset + j]);                                                    \
    }                                                                                                                 \
    EXPORT fmi3Status fmi3Set##Name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const T v[], size_t nv) { \
        TRANSFER(TYPE, STORE, m->STORE[e->offset + j] = v[at]);                                                       \
    }

TYPED(Float32, float, T_FLOAT32, xf)
TYPED(Int8, int8_t, T_INT8, xi)
TYPED(UInt8, uint8_t, T_UINT8, xi)
TYPED(Int16, int16_t, T_INT16, xi)
TYPED(UInt16, uint16_t, T_UINT16, xi)
TYPED(UInt32, uint32_t, T_UINT32, xi)
TYPED(Int64, int64_t, T_INT64, xi)
TYPED(UInt64, uint64_t, T_UINT64, xi)

/* Float64 and Int32: an EXTRA array, else the model's own array ARR (vr BASE + k is
 * ARR[k], k < N). Boolean and String: the model's own arrays only. */
#define NATIVE(Name, T, TYPE, ARR, BASE, N)                                                                           \
    EXPORT fmi3Status fmi3Get##Name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, T v[], size_t nv) {        \
        if (!((Model *)c)->awake) return fail(c, "a getter called before fmi3EnterInitializationMode");               \
        Model *m = c;                                                                                                 \
        size_t at = 0;                                                                                                \
        model_derivatives(m);                                                                                         \
        for (size_t k = 0; k < nvr; k++) {                                                                            \
            const Extra *e = extra(vr[k], TYPE);                                                                      \
            if (e != NULL) {                                                                                          \
                if (at + e->n > nv) return fail(m, "too few values");                                                 \
                for (size_t j = 0; j < e->n; j++) v[at++] = (T)m->STORE_OF_##TYPE[e->offset + j];                    \
            } else if (vr[k] >= (BASE) && vr[k] < (BASE) + (unsigned)(N) && at < nv) {                               \
                v[at++] = m->ARR[vr[k] - (BASE)];                                                                     \
            } else {                                                                                                  \
                return fail(m, "unknown value reference");                                                            \
            }                                                                                                         \
        }                                                                                                             \
        return at == nv ? fmi3OK : fail(m, "wrong number of values");                                                 \
    }                                                                                                                 \
    EXPORT fmi3Status fmi3Set##Name(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const T v[], size_t nv) { \
        Model *m = c;                                                                                                 \
        size_t at = 0;                                                                                                \
        for (size_t k = 0; k < nvr; k++) {                                                                            \
            const Extra *e = extra(vr[k], TYPE);                                                                      \
            if (e != NULL) {                                                                                          \
                if (at + e->n > nv) return fail(m, "too few values");                                                 \
                for (size_t j = 0; j < e->n; j++) m->STORE_OF_##TYPE[e->offset + j] = v[at++];                       \
            } else if (vr[k] >= (BASE) && vr[k] < (BASE) + (unsigned)(N) && at < nv) {                               \
                m->ARR[vr[k] - (BASE)] = v[at++];                                                                     \
            } else {                                                                                                  \
                return fail(m, "unknown value reference");                                                            \
            }                                                                                                         \
        }                                                                                                             \
        return at == nv ? fmi3OK : fail(m, "wrong number of values");                                                 \
    }

#define STORE_OF_T_FLOAT64 xf
#define STORE_OF_T_INT32 xi
NATIVE(Float64, double, T_FLOAT64, r, 0u, NR)
NATIVE(Int32, int32_t, T_INT32, i, 1000u, NI)

EXPORT fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean v[], size_t nv) {
    if (!((Model *)c)->awake) return fail(c, "a getter called before fmi3EnterInitializationMode");
    Model *m = c;
    model_derivatives(m);
    if (nv != nvr) return fail(m, "wrong number of values");
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] < 2000 || vr[k] >= 2000u + NB) return fail(m, "unknown value reference");
        v[k] = m->b[vr[k] - 2000] != 0;
    }
    return fmi3OK;
}
EXPORT fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Boolean v[], size_t nv) {
    Model *m = c;
    if (nv != nvr) return fail(m, "wrong number of values");
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] < 2000 || vr[k] >= 2000u + NB) return fail(m, "unknown value reference");
        m->b[vr[k] - 2000] = v[k];
    }
    return fmi3OK;
}
EXPORT fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String v[], size_t nv) {
    if (!((Model *)c)->awake) return fail(c, "a getter called before fmi3EnterInitializationMode");
    Model *m = c;
    model_derivatives(m);
    if (nv != nvr) return fail(m, "wrong number of values");
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] < 3000 || vr[k] >= 3000u + NS) return fail(m, "unknown value reference");
        v[k] = m->s[vr[k] - 3000];
    }
    return fmi3OK;
}
EXPORT fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String v[], size_t nv) {
    Model *m = c;
    if (nv != nvr) return fail(m, "wrong number of values");
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] < 3000 || vr[k] >= 3000u + NS) return fail(m, "unknown value reference");
        if (v[k] == NULL) return fail(m, "NULL string");
        strncpy(m->s[vr[k] - 3000], v[k], sizeof m->s[0] - 1);
    }
    return fmi3OK;
}
EXPORT fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[], fmi3Binary v[], size_t nv) {
    if (!((Model *)c)->awake) return fail(c, "a getter called before fmi3EnterInitializationMode");
    Model *m = c;
    size_t at = 0;
    model_derivatives(m);
    for (size_t k = 0; k < nvr; k++) {
        const Extra *e = extra(vr[k], T_BINARY);
        if (e == NULL) return fail(m, "unknown value reference");
        if (at + e->n > nv) return fail(m, "too few values");
        for (size_t j = 0; j < e->n; j++, at++) {
            sizes[at] = m->xb[e->offset + j].size;
            v[at] = m->xb[e->offset + j].bytes;
        }
    }
    return at == nv ? fmi3OK : fail(m, "wrong number of values");
}
EXPORT fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[], const fmi3Binary v[], size_t nv) {
    Model *m = c;
    size_t at = 0;
    for (size_t k = 0; k < nvr; k++) {
        const Extra *e = extra(vr[k], T_BINARY);
        if (e == NULL) return fail(m, "unknown value reference");
        if (at + e->n > nv) return fail(m, "too few values");
        for (size_t j = 0; j < e->n; j++, at++) {
            if (sizes[at] > sizeof m->xb[0].bytes) return fail(m, "binary value too long");
            memcpy(m->xb[e->offset + j].bytes, v[at], sizes[at]);
            m->xb[e->offset + j].size = sizes[at];
        }
    }
    return at == nv ? fmi3OK : fail(m, "wrong number of values");
}

/* Unsupported optional functions. */
EXPORT fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { (void)s; return fail(c, "no FMU state"); }
EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[],
                                               size_t nk, const double seed[], size_t ns, double sens[], size_t nsens) {
    (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
    return fail(c, "no directional derivatives");
}
EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return fail(c, "no configuration mode"); }
EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return fail(c, "no configuration mode"); }

/* Functions for clocks, partitions, FMU state bytes and dependencies: exported, as the
 * standard requires, and refused (each takes the instance first, the rest unread). */
EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance c) { return fail(c, "ActivateModelPartition is not supported"); }
EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance c) { return fail(c, "DeserializeFMUState is not supported"); }
EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return fail(c, "EvaluateDiscreteStates is not supported"); }
EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance c) { return fail(c, "GetAdjointDerivative is not supported"); }
EXPORT fmi3Status fmi3GetClock(fmi3Instance c) { return fail(c, "GetClock is not supported"); }
EXPORT fmi3Status fmi3GetIntervalDecimal(fmi3Instance c) { return fail(c, "GetIntervalDecimal is not supported"); }
EXPORT fmi3Status fmi3GetIntervalFraction(fmi3Instance c) { return fail(c, "GetIntervalFraction is not supported"); }
EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c) { return fail(c, "GetNumberOfVariableDependencies is not supported"); }
EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance c) { return fail(c, "GetOutputDerivatives is not supported"); }
EXPORT fmi3Status fmi3GetShiftDecimal(fmi3Instance c) { return fail(c, "GetShiftDecimal is not supported"); }
EXPORT fmi3Status fmi3GetShiftFraction(fmi3Instance c) { return fail(c, "GetShiftFraction is not supported"); }
EXPORT fmi3Status fmi3GetVariableDependencies(fmi3Instance c) { return fail(c, "GetVariableDependencies is not supported"); }
EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance c) { return fail(c, "SerializeFMUState is not supported"); }
EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c) { return fail(c, "SerializedFMUStateSize is not supported"); }
EXPORT fmi3Status fmi3SetClock(fmi3Instance c) { return fail(c, "SetClock is not supported"); }
EXPORT fmi3Status fmi3SetIntervalDecimal(fmi3Instance c) { return fail(c, "SetIntervalDecimal is not supported"); }
EXPORT fmi3Status fmi3SetIntervalFraction(fmi3Instance c) { return fail(c, "SetIntervalFraction is not supported"); }
EXPORT fmi3Status fmi3SetShiftDecimal(fmi3Instance c) { return fail(c, "SetShiftDecimal is not supported"); }
EXPORT fmi3Status fmi3SetShiftFraction(fmi3Instance c) { return fail(c, "SetShiftFraction is not supported"); }

/* Events, for Model Exchange and Co-Simulation alike. */
EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *again, fmi3Boolean *terminate, fmi3Boolean *nominals,
                                           fmi3Boolean *values, fmi3Boolean *next_defined, double *next_time) {
    Model *m = c;
    int changed = 0, term = 0, defined = 0;
    double next = 0;
    m->again = 0;
    model_event(m, &changed, &term, &defined, &next);
    m->next_defined = defined;
    m->next_time = next;
    *again = m->again != 0;
    *terminate = term != 0;
    *nominals = false;
    *values = changed != 0;
    *next_defined = defined != 0;
    *next_time = next;
    return fmi3OK;
}

/* Model Exchange. */
EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { (void)c; return fmi3OK; }
#ifdef MODEL_STEP_EVENT
static int model_step_event(Model *m);
#endif
EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_prior, fmi3Boolean *enter, fmi3Boolean *terminate) {
    (void)no_prior;
#ifdef MODEL_STEP_EVENT
    *enter = model_step_event(c) != 0;
#else
    (void)c;
    *enter = false;
#endif
    *terminate = false;
    return fmi3OK;
}
EXPORT fmi3Status fmi3SetTime(fmi3Instance c, double t) { ((Model *)c)->time = t; return fmi3OK; }
EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance c, const double x[], size_t n) {
    Model *m = c;
    if (n != NX) return fail(m, "wrong number of states");
    for (size_t k = 0; k < n; k++) m->r[state_vrs[k]] = x[k];
    return fmi3OK;
}
EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance c, double x[], size_t n) {
    Model *m = c;
    if (n != NX) return fail(m, "wrong number of states");
    for (size_t k = 0; k < n; k++) x[k] = m->r[state_vrs[k]];
    return fmi3OK;
}
EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, double dx[], size_t n) {
    Model *m = c;
    if (n != NX) return fail(m, "wrong number of states");
    model_derivatives(m);
    for (size_t k = 0; k < n; k++) dx[k] = m->r[der_vrs[k]];
    return fmi3OK;
}
EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance c, double z[], size_t n) {
    Model *m = c;
    double all[AT_LEAST_ONE(NZ)];
    if (n != NZ) return fail(m, "wrong number of event indicators");
    model_indicators(m, all);
    for (size_t k = 0; k < n; k++) z[k] = all[k];
    return fmi3OK;
}
EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, double x[], size_t n) {
    (void)c;
    for (size_t k = 0; k < n; k++) x[k] = 1.0;
    return fmi3OK;
}
EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) { (void)c; *n = NZ; return fmi3OK; }
EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) { (void)c; *n = NX; return fmi3OK; }

/* Co-Simulation: forward Euler at CS_STEP with events at the internal steps. */
EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance c) { (void)c; return fmi3OK; }
#ifdef CS_STEP
EXPORT fmi3Status fmi3DoStep(fmi3Instance c, double t, double h, fmi3Boolean no_prior, fmi3Boolean *event_needed,
                             fmi3Boolean *terminate, fmi3Boolean *early, double *last) {
    Model *m = c;
    (void)no_prior;
    double end = t + h;
    *event_needed = false;
    *terminate = false;
    *early = false;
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
            int changed = 0, term = 0, next_defined = 0, rounds = 0;
            double next_time = 0;
            do {
                m->again = 0;
                model_event(m, &changed, &term, &next_defined, &next_time);
            } while (m->again && ++rounds < 100);
            m->next_defined = next_defined;
            m->next_time = next_time;
            if (term) {
                *terminate = true;
                *last = m->time;
                return fmi3OK;
            }
        }
    }
    m->time = end;
    *last = end;
    return fmi3OK;
}
#else
EXPORT fmi3Status fmi3DoStep(fmi3Instance c) { return fail(c, "no Co-Simulation"); }
#endif
