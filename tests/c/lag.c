/* A minimal FMI 2.0 Co-Simulation FMU written in C, independent of the Rust export
 * layer: a first-order lag  x' = (k u - x) / tau,  y = x, stepped exactly.
 *
 * Value references: 0 u (input), 1 y (output), 2 k (parameter), 3 tau (parameter).
 *
 * Compile-time switches make it misbehave for the tests:
 *   FAIL_DOSTEP   fmi2DoStep returns fmi2Error from t >= 0.5 on
 *   NAN_OUTPUT    y is NaN from t >= 0.5 on
 *   OMIT_SYMBOL   fmi2GetRealStatus is not exported
 *   CRASH_ABOVE=v fmi2DoStep writes through a null pointer (SIGSEGV) when u > v
 *   HANG_ABOVE=v  fmi2DoStep never returns when u > v
 *   STEP_COST     a fifth variable, the parameter step_cost (value reference 4): the wall
 *                 time in seconds each fmi2DoStep takes, slept (slow.c, an expensive plant)
 *   EXIT_ABOVE=v  fmi2DoStep calls exit(0) when u > v
 *   PRINT_STDOUT  fmi2DoStep prints a line to stdout
 *   CRASH_IN_FREE fmi2FreeInstance writes through a null pointer
 *   NEEDS_PYTHON  the library uses the symbol _Py_NoneStruct, which only a loaded
 *                 libpython defines (as FMUs exported from Python do)
 *
 * fmi2Terminate appends a line to the file $LAG_TERMINATE_LOG when that is set.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fmi2_types.h"
#ifdef STEP_COST
#include <time.h>
#define NVARS 5
#else
#define NVARS 4
#endif

typedef struct {
    fmi2CallbackFunctions cb;
    char name[64];
    double v[NVARS];
    double time;
} Lag;

static void start_values(Lag *m) {
    m->v[0] = 0.0;
    m->v[1] = 0.0;
    m->v[2] = 1.0;
    m->v[3] = 0.5;
#ifdef STEP_COST
    m->v[4] = 0.0;
#endif
    m->time = 0.0;
}

static fmi2Status fail(Lag *m, const char *what) {
    if (m->cb.logger) m->cb.logger(m->cb.componentEnvironment, m->name, fmi2Error, "logStatusError", "%s is not supported", what);
    return fmi2Error;
}

#ifdef NEEDS_PYTHON
extern int _Py_NoneStruct;
EXPORT int lag_python_none(void) { return _Py_NoneStruct; }
#endif

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)c; (void)on; (void)n; (void)cats;
    return fmi2OK;
}

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                                     const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean log) {
    (void)res; (void)visible; (void)log;
    if (type != fmi2CoSimulation || guid == NULL || strcmp(guid, "{8c4e810f-3df3-4a00-8276-176fa3c9f000}") != 0) return NULL;
    Lag *m = calloc(1, sizeof(Lag));
    if (m == NULL) return NULL;
    m->cb = *cb;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    start_values(m);
    return m;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
#ifdef CRASH_IN_FREE
    static int *volatile nowhere = NULL;
    *nowhere = 1;
#endif
    free(c);
}
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol, fmi2Real start, fmi2Boolean sd, fmi2Real stop) {
    (void)td; (void)tol; (void)sd; (void)stop;
    ((Lag *)c)->time = start;
    return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    const char *log = getenv("LAG_TERMINATE_LOG");
    FILE *f = log ? fopen(log, "a") : NULL;
    if (f) {
        fprintf(f, "terminate %s at t = %g\n", ((Lag *)c)->name, ((Lag *)c)->time);
        fclose(f);
    }
    return fmi2OK;
}
EXPORT fmi2Status fmi2Reset(fmi2Component c) { start_values(c); return fmi2OK; }

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Lag *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NVARS) return fail(m, "this value reference");
        value[i] = m->v[vr[i]];
#ifdef NAN_OUTPUT
        if (vr[i] == 1 && m->time >= 0.5) value[i] = NAN;
#endif
#ifdef INF_OUTPUT
        if (vr[i] == 1 && m->time >= 0.5) value[i] = -INFINITY;
#endif
    }
    return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Lag *m = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= NVARS || vr[i] == 1) return fail(m, "setting this value reference");
        m->v[vr[i]] = value[i];
    }
    return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)vr; (void)v; return n ? fail(c, "GetInteger") : fmi2OK; }
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)vr; (void)v; return n ? fail(c, "GetBoolean") : fmi2OK; }
EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)vr; (void)v; return n ? fail(c, "GetString") : fmi2OK; }
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)vr; (void)v; return n ? fail(c, "SetInteger") : fmi2OK; }
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)vr; (void)v; return n ? fail(c, "SetBoolean") : fmi2OK; }
EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)vr; (void)v; return n ? fail(c, "SetString") : fmi2OK; }
EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return fail(c, "GetFMUstate"); }
EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return fail(c, "SetFMUstate"); }
EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return fail(c, "FreeFMUstate"); }
EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return fail(c, "SerializedFMUstateSize"); }
EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return fail(c, "SerializeFMUstate"); }
EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)s; (void)b; (void)n; return fail(c, "DeSerializeFMUstate"); }
EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference a[], size_t na, const fmi2ValueReference b[], size_t nb, const fmi2Real dv[], fmi2Real df[]) {
    (void)a; (void)na; (void)b; (void)nb; (void)dv; (void)df;
    return fail(c, "GetDirectionalDerivative");
}
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) { (void)vr; (void)n; (void)o; (void)v; return fail(c, "SetRealInputDerivatives"); }
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { (void)vr; (void)n; (void)o; (void)v; return fail(c, "GetRealOutputDerivatives"); }

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Lag *m = c;
    (void)no_prior;
#ifdef FAIL_DOSTEP
    if (t >= 0.5) {
        m->cb.logger(m->cb.componentEnvironment, m->name, fmi2Error, "logStatusError", "solver failure at t = %g (step %g)", t, h);
        return fmi2Error;
    }
#endif
#ifdef DOSTEP_STATUS
    /* -DDOSTEP_STATUS=fmi2Discard or fmi2Fatal: the step from t = 0.5 fails that way. */
    if (t >= 0.5) {
        m->cb.logger(m->cb.componentEnvironment, m->name, DOSTEP_STATUS, "logStatusError", "step refused at t = %g", t);
        return DOSTEP_STATUS;
    }
#endif
#ifdef CRASH_ABOVE
    if (m->v[0] > CRASH_ABOVE) {
        static int *volatile nowhere = NULL;
        *nowhere = 1;
    }
#endif
#ifdef HANG_ABOVE
    if (m->v[0] > HANG_ABOVE)
        for (;;) sleep(1);
#endif
#ifdef EXIT_ABOVE
    if (m->v[0] > EXIT_ABOVE) exit(0);
#endif
#ifdef PRINT_STDOUT
    printf("lag: stepping from t = %g\n", t);
#endif
#ifdef HUGE_LOG
    /* Every step logs a message of 50 million characters, and the step from t = 0.5 fails. */
    m->cb.logger(m->cb.componentEnvironment, m->name, t >= 0.5 ? fmi2Error : fmi2OK, "logAll", "%*s|", 50000000, "x");
    if (t >= 0.5) return fmi2Error;
#endif
#ifdef STEP_COST
    if (m->v[4] > 0.0) {
        struct timespec cost = {(time_t)m->v[4], (long)((m->v[4] - (time_t)m->v[4]) * 1e9)};
        while (nanosleep(&cost, &cost) != 0) {}
    }
#endif
    double a = 1.0 - exp(-h / m->v[3]);
    m->v[1] += (m->v[2] * m->v[0] - m->v[1]) * a;
    m->time = t + h;
    return fmi2OK;
}
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return fail(c, "CancelStep"); }
EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { (void)k; (void)v; return fail(c, "GetStatus"); }
#ifndef OMIT_SYMBOL
EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) { (void)k; (void)v; return fail(c, "GetRealStatus"); }
#endif
EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { (void)k; (void)v; return fail(c, "GetIntegerStatus"); }
EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) { (void)k; (void)v; return fail(c, "GetBooleanStatus"); }
EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { (void)k; (void)v; return fail(c, "GetStringStatus"); }
