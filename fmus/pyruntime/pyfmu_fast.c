/*
 * pyfmu_fast.c - the per-step path: fmi2Get/Set of Real, Integer, Boolean and fmi2DoStep.
 *
 * The facade keeps every Real, Integer and Boolean value in an array.array indexed by value
 * reference and hands their addresses to the shim once per instance (layout()), together with
 * one flag per value reference that says which the shim may write itself (the inputs), and a
 * two-double control block [t, h]. Then
 *   - fmi2Get* is a memory copy (outside step mode the facade first brings its outputs up to date:
 *     refresh());
 *   - fmi2Set* of inputs is a memory copy; of parameters it is a call of the facade's set(),
 *     which checks causality, variability and min/max;
 *   - fmi2DoStep writes [t, h] and makes ONE Python call without arguments: step().
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pyfmu.h"

#define SHIM(c) ((Shim *)(c))

static void *address(PyObject *t, ptrdiff_t i) { return py.LongAsVoidPtr(py.TupleGetItem(t, i)); }
static size_t count(PyObject *t, ptrdiff_t i) { return (size_t)py.LongAsLong(py.TupleGetItem(t, i)); }

/* Right after instantiation (GIL held): the facade's arrays. */
int pyfmu_attach(Shim *s)
{
    PyObject *r = py.CallMethod(s->obj, "layout", NULL);
    int ok = r && py.TupleSize(r) == 10;
    if (ok) {
        s->R = address(r, 0);
        s->nR = count(r, 1);
        s->I = address(r, 2);
        s->nI = count(r, 3);
        s->B = address(r, 4);
        s->nB = count(r, 5);
        s->ctl = address(r, 6);
        s->inR = address(r, 7);
        s->inI = address(r, 8);
        s->inB = address(r, 9);
        ok = !py.ErrOccurred() && s->ctl;
    }
    if (r) py.DecRef(r);
    if (!ok) {
        py.ErrClear();
        pyfmu_log(s, fmi2Error, "logStatusError", "%s: the facade has no usable layout()", MID);
        return -1;
    }
    s->step = py.GetAttrString(s->obj, "step");
    if (!s->step) {
        py.ErrClear();
        pyfmu_log(s, fmi2Error, "logStatusError", "%s: the facade has no step()", MID);
        return -1;
    }
    return 0;
}

void pyfmu_detach(Shim *s)
{
    if (s->step) py.DecRef(s->step);
    if (s->strings) py.DecRef(s->strings);
    if (s->obj) py.DecRef(s->obj);
    s->step = s->strings = s->obj = NULL;
    s->R = NULL; s->I = NULL; s->B = NULL; s->ctl = NULL;
    s->inR = s->inI = s->inB = NULL;
    s->nR = s->nI = s->nB = 0;
}

static int vrs_ok(Shim *s, const char *fn, const fmi2ValueReference vr[], size_t nvr, size_t n)
{
    size_t i;
    for (i = 0; i < nvr; i++)
        if (vr[i] >= n) {
            pyfmu_log(s, fmi2Error, "logStatusError", "%s: no variable with value reference %u", fn, vr[i]);
            return 0;
        }
    return 1;
}

/* outside step mode the outputs follow the parameters (and, at initialisation, the inputs) */
static fmi2Status refresh(Shim *s, const char *fn)
{
    fmi2Status st;
    int g;
    if (s->mode == S_STEP_COMPLETE) return fmi2OK;
    g = py.GILState_Ensure();
    st = pyfmu_result(s, py.CallMethod(s->obj, "refresh", NULL), fn);
    py.GILState_Release(g);
    return st;
}

#define GETTER(TYPE, Name, ARR, N)                                                                   \
    fmi2Status fmi2Get##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, TYPE value[]) \
    {                                                                                                \
        Shim *s = SHIM(c);                                                                           \
        size_t i;                                                                                    \
        if (!pyfmu_allowed(s, F_Get, "fmi2Get" #Name)) return fmi2Error;                             \
        if (nvr == 0) return fmi2OK;                                                                 \
        if (!vr || !value || !vrs_ok(s, "fmi2Get" #Name, vr, nvr, s->N)) return fmi2Error;           \
        if (s->mode != S_STEP_COMPLETE && refresh(s, "fmi2Get" #Name) > fmi2Warning) return fmi2Error; \
        for (i = 0; i < nvr; i++) value[i] = s->ARR[vr[i]];                                          \
        return fmi2OK;                                                                               \
    }

GETTER(fmi2Real, Real, R, nR)
GETTER(fmi2Integer, Integer, I, nI)
GETTER(fmi2Boolean, Boolean, B, nB)

/* Inputs: copied here. Anything else: the facade's set(kind, vrs, values) checks and stores. */
#define SETTER(TYPE, Name, ARR, N, IN, KIND)                                                         \
    fmi2Status fmi2Set##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,             \
                             const TYPE value[])                                                     \
    {                                                                                                \
        Shim *s = SHIM(c);                                                                           \
        size_t i;                                                                                    \
        fmi2Status st;                                                                               \
        int g;                                                                                       \
        PyObject *v, *x;                                                                             \
        if (!pyfmu_allowed(s, F_Set, "fmi2Set" #Name)) return fmi2Error;                             \
        if (nvr == 0) return fmi2OK;                                                                 \
        if (!vr || !value || !vrs_ok(s, "fmi2Set" #Name, vr, nvr, s->N)) return fmi2Error;           \
        for (i = 0; i < nvr && s->IN[vr[i]]; i++) {}                                                 \
        if (i == nvr) {                                                                              \
            for (i = 0; i < nvr; i++) s->ARR[vr[i]] = value[i];                                      \
            return fmi2OK;                                                                           \
        }                                                                                            \
        g = py.GILState_Ensure();                                                                    \
        v = py.BytesFromStringAndSize((const char *)vr, (ptrdiff_t)(nvr * sizeof vr[0]));            \
        x = py.BytesFromStringAndSize((const char *)value, (ptrdiff_t)(nvr * sizeof value[0]));      \
        st = pyfmu_result(s, (v && x) ? py.CallMethod(s->obj, "set", "sOO", KIND, v, x) : NULL,      \
                          "fmi2Set" #Name);                                                          \
        if (v) py.DecRef(v);                                                                         \
        if (x) py.DecRef(x);                                                                         \
        py.GILState_Release(g);                                                                      \
        return st;                                                                                   \
    }

SETTER(fmi2Real, Real, R, nR, inR, "Real")
SETTER(fmi2Integer, Integer, I, nI, inI, "Integer")
SETTER(fmi2Boolean, Boolean, B, nB, inB, "Boolean")

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Shim *s = SHIM(c);
    fmi2Status st;
    int g;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!pyfmu_allowed(s, F_DoStep, "fmi2DoStep")) return fmi2Error;
    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize) || !isfinite(currentCommunicationPoint)) {
        pyfmu_log(s, fmi2Error, "logStatusError",
                  "fmi2DoStep refused: communication step size %g at t = %g (must be finite and > 0)",
                  communicationStepSize, currentCommunicationPoint);
        return fmi2Error; /* a refused call changes nothing */
    }
    s->ctl[0] = currentCommunicationPoint;
    s->ctl[1] = communicationStepSize;
    g = py.GILState_Ensure();
    st = pyfmu_result(s, py.CallObject(s->step, NULL), "fmi2DoStep");
    py.GILState_Release(g);
    return st;
}
