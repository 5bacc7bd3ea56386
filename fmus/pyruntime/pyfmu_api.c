/*
 * pyfmu_api.c - the FMI 2.0 Co-Simulation API of a Python-backed FMU (all but the per-step calls,
 * which are in pyfmu_fast.c).
 *
 *   - the state machine: MASKS holds, per function, the modes it is allowed in (FMI 2.0, section
 *     4.2.4, as the MASK_ macros of the Modelica Reference FMUs); a refused call is reported
 *     and changes nothing;
 *   - lifecycle: each call is one call of the facade object, which returns an fmi2Status (plus
 *     PYFMU_MESSAGES when it queued log messages: they are fetched and handed to the host's
 *     logger); the facade catches its own exceptions, and one that escapes all the same is
 *     reported with its text and puts the instance into the error state (fmi2Reset recovers):
 *     the shim holds nothing but references, so nothing dangles;
 *   - FMU state: the facade's pickled state (bytes) plus the shim's mode;
 *   - logging: errors always reach the host's logger, other messages only when debug logging
 *     is on for their category.
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pyfmu.h"

#define SHIM(c) ((Shim *)(c))

static const char *mode_name[N_MODES] = {"instantiated", "initialization mode", "step complete",
                                         "terminated", "error", "fatal"};

#define M(x) (1u << (x))
#define MASK_LIVE (M(S_INSTANTIATED) | M(S_INIT_MODE) | M(S_STEP_COMPLETE) | M(S_TERMINATED) | M(S_ERROR))

static const unsigned MASKS[N_FUNCTIONS] = {
    [F_SetDebugLogging] = MASK_LIVE,
    [F_SetupExperiment] = M(S_INSTANTIATED),
    [F_EnterInitializationMode] = M(S_INSTANTIATED),
    [F_ExitInitializationMode] = M(S_INIT_MODE),
    [F_Terminate] = M(S_STEP_COMPLETE) | M(S_ERROR),
    [F_Reset] = MASK_LIVE,
    [F_Get] = M(S_INIT_MODE) | M(S_STEP_COMPLETE) | M(S_TERMINATED) | M(S_ERROR),
    [F_Set] = M(S_INSTANTIATED) | M(S_INIT_MODE) | M(S_STEP_COMPLETE),
    [F_DoStep] = M(S_STEP_COMPLETE),
    [F_GetFMUstate] = MASK_LIVE,
    [F_SetFMUstate] = MASK_LIVE,
    [F_SerializeFMUstate] = MASK_LIVE,
    [F_DeSerializeFMUstate] = MASK_LIVE,
};

typedef struct {
    Mode mode;
    PyObject *state; /* bytes */
} ShimState;

/* ------------------------------------------------------------------------ */
/* logging                                                                   */

/* The host's logger takes a printf format: every '%' of the text is doubled. */
static void forward(const fmi2CallbackFunctions *f, const char *name, fmi2Status status, const char *category,
                    const char *msg)
{
    char buf[4096];
    size_t i = 0;
    if (!f || !f->logger) return;
    for (; *msg && i + 2 < sizeof buf; msg++) {
        if (*msg == '%') buf[i++] = '%';
        buf[i++] = *msg;
    }
    buf[i] = 0;
    f->logger(f->componentEnvironment, name ? name : "", status, category, buf);
}

static int category_enabled(const Shim *s, const char *category)
{
    size_t i;
    if (!s->logging_on) return 0;
    if (s->n_categories == 0) return 1;
    for (i = 0; i < s->n_categories; i++) {
        if (strcmp(s->categories[i], "logAll") == 0) return 1;
        if (category && strcmp(s->categories[i], category) == 0) return 1;
    }
    return 0;
}

static void emit(Shim *s, fmi2Status status, const char *category, const char *text)
{
    if (status >= fmi2Error) forward(&s->host, s->instance_name, fmi2Error, "logStatusError", text);
    else if (category_enabled(s, category)) forward(&s->host, s->instance_name, status, category, text);
}

void pyfmu_log(Shim *s, fmi2Status status, const char *category, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    if (!s) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    emit(s, status, category, buf);
}

static void early_log(const fmi2CallbackFunctions *f, fmi2String name, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void early_log(const fmi2CallbackFunctions *f, fmi2String name, const char *fmt, ...)
{
    char buf[3072];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    forward(f, name, fmi2Error, "logStatusError", buf);
}

/* the facade's queued messages, "status|category|text" each (GIL held) */
static void drain(Shim *s)
{
    int n;
    for (n = 0; n < 10000; n++) {
        PyObject *m = py.CallMethod(s->obj, "pop_log", NULL);
        const char *text, *bar1, *bar2;
        ptrdiff_t len;
        char category[64];
        if (!m) { py.ErrClear(); return; }
        text = py.UnicodeAsUTF8AndSize(m, &len);
        if (!text) { py.ErrClear(); py.DecRef(m); return; }
        bar1 = strchr(text, '|');
        bar2 = bar1 ? strchr(bar1 + 1, '|') : NULL;
        if (bar1 && bar2 && (size_t)(bar2 - bar1 - 1) < sizeof category) {
            memcpy(category, bar1 + 1, (size_t)(bar2 - bar1 - 1));
            category[bar2 - bar1 - 1] = 0;
            emit(s, (fmi2Status)atoi(text), category, bar2 + 1);
        }
        py.DecRef(m);
    }
}

/* an exception that escaped the facade: its text (GIL held) */
static void report_exception(Shim *s, const char *fn)
{
    PyObject *type = NULL, *value = NULL, *tb = NULL, *str;
    const char *text = NULL;
    py.ErrFetch(&type, &value, &tb);
    str = value ? py.ObjectStr(value) : (type ? py.ObjectStr(type) : NULL);
    if (str) text = py.UnicodeAsUTF8AndSize(str, NULL);
    if (!text) py.ErrClear();
    pyfmu_log(s, fmi2Error, "logStatusError", "%s: an exception escaped the facade: %s", fn, text ? text : "?");
    if (str) py.DecRef(str);
    if (type) py.DecRef(type);
    if (value) py.DecRef(value);
    if (tb) py.DecRef(tb);
}

/* status of a facade call's result r (a new reference or NULL; GIL held); errors -> error mode */
fmi2Status pyfmu_result(Shim *s, PyObject *r, const char *fn)
{
    long st;
    if (!r) {
        report_exception(s, fn);
        st = fmi2Error;
    } else {
        st = py.LongAsLong(r);
        py.DecRef(r);
        if (st == -1 && py.ErrOccurred()) {
            py.ErrClear();
            pyfmu_log(s, fmi2Error, "logStatusError", "%s: the facade returned no status", fn);
            st = fmi2Error;
        }
        if (st & PYFMU_MESSAGES) drain(s);
        st &= ~PYFMU_MESSAGES;
    }
    if (st >= fmi2Error) {
        st = fmi2Error; /* one instance's failure; the others are fine */
        s->mode = S_ERROR;
    }
    return (fmi2Status)st;
}

int pyfmu_allowed(Shim *s, Function f, const char *name)
{
    if (!s) return 0;
    if (MASKS[f] & M(s->mode)) return 1;
    pyfmu_log(s, fmi2Error, "logStatusError", "%s is not allowed in state '%s' (FMI 2.0 co-simulation)", name,
              mode_name[s->mode]);
    return 0;
}

/* one facade method without arguments; the new mode on success */
static fmi2Status call(Shim *s, Function f, const char *fn, const char *method, Mode next)
{
    fmi2Status st;
    int g;
    if (!pyfmu_allowed(s, f, fn)) return fmi2Error;
    g = py.GILState_Ensure();
    st = pyfmu_result(s, py.CallMethod(s->obj, method, NULL), fn);
    py.GILState_Release(g);
    if (st <= fmi2Warning) s->mode = next;
    return st;
}

/* ------------------------------------------------------------------------ */
/* instances                                                                 */

static int check_guid(const char *resources, const char *guid, char *err, size_t errlen)
{
    char path[4096];
    char *xml, *p, *q;
    int ok;
    snprintf(path, sizeof path, "%s/modelDescription.xml", resources);
    xml = pyfmu_read_file(path, NULL);
    if (!xml) {
        snprintf(err, errlen, "cannot read %s", path);
        return -1;
    }
    p = strstr(xml, " guid=\"");
    q = p ? strchr(p + 7, '"') : NULL;
    ok = p && q && guid && (size_t)(q - p - 7) == strlen(guid) && strncmp(p + 7, guid, strlen(guid)) == 0;
    if (!ok) {
        if (p && q) *q = 0;
        snprintf(err, errlen, "GUID mismatch: host passed %s, this FMU is %s", guid ? guid : "(null)",
                 p ? p + 7 : "(unknown)");
    }
    free(xml);
    return ok ? 0 : -1;
}

/* the facade object of a new instance (GIL held) */
static PyObject *make_facade(Shim *s, const char *resources)
{
    char module[600];
    const char *dot = strrchr(pyfmu_facade, '.');
    PyObject *mod, *cls, *obj;
    if (!dot) return NULL;
    snprintf(module, sizeof module, "%s.%.*s", pyfmu_package, (int)(dot - pyfmu_facade), pyfmu_facade);
    mod = py.ImportModule(module);
    if (!mod) { report_exception(s, "fmi2Instantiate (importing the facade)"); return NULL; }
    cls = py.GetAttrString(mod, dot + 1);
    py.DecRef(mod);
    if (!cls) { report_exception(s, "fmi2Instantiate"); return NULL; }
    obj = py.CallFunction(cls, "ss", resources, s->instance_name);
    py.DecRef(cls);
    if (!obj) report_exception(s, "fmi2Instantiate");
    return obj;
}

static void free_shim(Shim *s)
{
    size_t i;
    for (i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->instance_name);
    free(s);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    char err[3072];
    char *resources;
    Shim *s;
    int g, ok;
    (void)visible;
    if (fmuType != fmi2CoSimulation) {
        early_log(functions, instanceName, "%s supports Co-Simulation only", MID);
        return NULL;
    }
    if (!instanceName || !*instanceName) {
        early_log(functions, instanceName, "missing instance name");
        return NULL;
    }
    resources = pyfmu_uri_to_path(fmuResourceLocation);
    if (!resources) {
        early_log(functions, instanceName, "%s needs fmuResourceLocation", MID);
        return NULL;
    }
    if (check_guid(resources, fmuGUID, err, sizeof err) != 0 || pyfmu_start(resources, err, sizeof err) != 0) {
        early_log(functions, instanceName, "%s: %s", MID, err);
        free(resources);
        return NULL;
    }
    s = calloc(1, sizeof *s);
    if (!s) { free(resources); return NULL; }
    if (functions) s->host = *functions;
    s->instance_name = strdup(instanceName);
    s->logging_on = loggingOn ? 1 : 0;
    s->mode = S_INSTANTIATED;
    g = py.GILState_Ensure();
    s->obj = make_facade(s, resources);
    ok = s->obj && pyfmu_attach(s) == 0;
    if (ok) {
        PyObject *r = py.CallMethod(s->obj, "status", NULL); /* messages of the construction, its status */
        ok = pyfmu_result(s, r, "fmi2Instantiate") <= fmi2Warning;
    }
    if (!ok) pyfmu_detach(s);
    py.GILState_Release(g);
    free(resources);
    if (!ok) {
        free_shim(s);
        return NULL;
    }
    s->mode = S_INSTANTIATED;
    return s;
}

void fmi2FreeInstance(fmi2Component c)
{
    Shim *s = SHIM(c);
    int g;
    if (!s) return;
    if (py.IsInitialized()) { /* a Python host that has already finalised its interpreter: nothing to release */
        g = py.GILState_Ensure();
        pyfmu_detach(s);
        py.GILState_Release(g);
    }
    free_shim(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Shim *s = SHIM(c);
    size_t i;
    if (!pyfmu_allowed(s, F_SetDebugLogging, "fmi2SetDebugLogging")) return fmi2Error;
    for (i = 0; i < s->n_categories; i++) free(s->categories[i]);
    s->n_categories = 0;
    s->logging_on = loggingOn ? 1 : 0;
    if (nCategories > MAX_CATEGORIES) nCategories = MAX_CATEGORIES;
    for (i = 0; i < nCategories; i++)
        if (categories && categories[i]) s->categories[s->n_categories++] = strdup(categories[i]);
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Shim *s = SHIM(c);
    fmi2Status st;
    int g;
    (void)toleranceDefined;
    (void)tolerance;
    if (!pyfmu_allowed(s, F_SetupExperiment, "fmi2SetupExperiment")) return fmi2Error;
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        pyfmu_log(s, fmi2Error, "logStatusError", "fmi2SetupExperiment: invalid start/stop time %g/%g", startTime,
                  stopTime);
        return fmi2Error;
    }
    g = py.GILState_Ensure();
    st = pyfmu_result(s, py.CallMethod(s->obj, "setup_experiment", "d", startTime), "fmi2SetupExperiment");
    py.GILState_Release(g);
    return st;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    return call(SHIM(c), F_EnterInitializationMode, "fmi2EnterInitializationMode", "enter_initialization_mode",
                S_INIT_MODE);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    return call(SHIM(c), F_ExitInitializationMode, "fmi2ExitInitializationMode", "exit_initialization_mode",
                S_STEP_COMPLETE);
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    return call(SHIM(c), F_Terminate, "fmi2Terminate", "terminate", S_TERMINATED);
}

fmi2Status fmi2Reset(fmi2Component c)
{
    return call(SHIM(c), F_Reset, "fmi2Reset", "reset", S_INSTANTIATED);
}

/* Strings: through the facade (none of the project's FMUs has one on its per-step path) */
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    Shim *s = SHIM(c);
    fmi2Status st = fmi2OK;
    PyObject *v, *r;
    size_t i;
    int g;
    if (!pyfmu_allowed(s, F_Get, "fmi2GetString")) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    if (!vr || !value) return fmi2Error;
    g = py.GILState_Ensure();
    v = py.BytesFromStringAndSize((const char *)vr, (ptrdiff_t)(nvr * sizeof vr[0]));
    r = v ? py.CallMethod(s->obj, "get_string", "O", v) : NULL;
    if (v) py.DecRef(v);
    if (!r || py.TupleSize(r) != (ptrdiff_t)nvr + 1) {
        st = pyfmu_result(s, r, "fmi2GetString");
        if (st < fmi2Error) { s->mode = S_ERROR; st = fmi2Error; }
    } else {
        PyObject *code = py.TupleGetItem(r, 0);
        py.IncRef(code);
        st = pyfmu_result(s, code, "fmi2GetString");
        for (i = 0; st < fmi2Error && i < nvr; i++) {
            value[i] = py.UnicodeAsUTF8AndSize(py.TupleGetItem(r, (ptrdiff_t)i + 1), NULL);
            if (!value[i]) { py.ErrClear(); value[i] = ""; }
        }
        if (s->strings) py.DecRef(s->strings);
        s->strings = r; /* the texts stay valid until the next fmi2GetString */
    }
    py.GILState_Release(g);
    return st;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    Shim *s = SHIM(c);
    fmi2Status st;
    PyObject *v, *x;
    char *joined;
    size_t i, n = 0;
    int g;
    if (!pyfmu_allowed(s, F_Set, "fmi2SetString")) return fmi2Error;
    if (nvr == 0) return fmi2OK;
    if (!vr || !value) return fmi2Error;
    for (i = 0; i < nvr; i++) n += strlen(value[i] ? value[i] : "") + 1;
    joined = malloc(n + 1);
    if (!joined) return fmi2Error;
    for (n = 0, i = 0; i < nvr; i++) {
        size_t k = strlen(value[i] ? value[i] : "");
        memcpy(joined + n, value[i] ? value[i] : "", k);
        joined[n + k] = 0;
        n += k + 1;
    }
    g = py.GILState_Ensure();
    v = py.BytesFromStringAndSize((const char *)vr, (ptrdiff_t)(nvr * sizeof vr[0]));
    x = py.BytesFromStringAndSize(joined, (ptrdiff_t)n);
    st = pyfmu_result(s, (v && x) ? py.CallMethod(s->obj, "set", "sOO", "String", v, x) : NULL, "fmi2SetString");
    if (v) py.DecRef(v);
    if (x) py.DecRef(x);
    py.GILState_Release(g);
    free(joined);
    return st;
}

/* ------------------------------------------------------------------------ */
/* not provided                                                              */

fmi2Status fmi2CancelStep(fmi2Component c)
{
    pyfmu_log(SHIM(c), fmi2Error, "logStatusError", "fmi2CancelStep: doStep never returns fmi2Pending");
    return fmi2Error;
}

#define STATUS_GETTER(Name, TYPE)                                                                 \
    fmi2Status fmi2Get##Name(fmi2Component c, const fmi2StatusKind k, TYPE *value)                \
    {                                                                                             \
        (void)k;                                                                                  \
        (void)value;                                                                              \
        pyfmu_log(SHIM(c), fmi2Warning, "logStatusWarning", "fmi2Get" #Name ": doStep is synchronous"); \
        return fmi2Discard;                                                                       \
    }
STATUS_GETTER(Status, fmi2Status)
STATUS_GETTER(RealStatus, fmi2Real)
STATUS_GETTER(IntegerStatus, fmi2Integer)
STATUS_GETTER(BooleanStatus, fmi2Boolean)
STATUS_GETTER(StringStatus, fmi2String)

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    pyfmu_log(SHIM(c), fmi2Error, "logStatusError", "fmi2SetRealInputDerivatives: canInterpolateInputs is false");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    pyfmu_log(SHIM(c), fmi2Error, "logStatusError", "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    pyfmu_log(SHIM(c), fmi2Error, "logStatusError", "fmi2GetDirectionalDerivative: not provided");
    return fmi2Error;
}

/* ------------------------------------------------------------------------ */
/* FMU state: the facade's pickled state (bytes) plus the shim's mode        */

static void drop_state(ShimState *w)
{
    if (w && w->state && py.IsInitialized()) {
        int g = py.GILState_Ensure();
        py.DecRef(w->state);
        py.GILState_Release(g);
    }
    if (w) w->state = NULL;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Shim *s = SHIM(c);
    ShimState *w;
    PyObject *r;
    Mode mode;
    int g;
    if (!pyfmu_allowed(s, F_GetFMUstate, "fmi2GetFMUstate")) return fmi2Error;
    if (!FMUstate) return fmi2Error;
    mode = s->mode;
    g = py.GILState_Ensure();
    r = py.CallMethod(s->obj, "get_state", NULL);
    if (!r || py.BytesSize(r) <= 0) {
        if (r) { py.DecRef(r); r = NULL; }
        py.ErrClear();
        /* the facade queued the reason */
        pyfmu_result(s, py.CallMethod(s->obj, "status", NULL), "fmi2GetFMUstate");
        py.GILState_Release(g);
        pyfmu_log(s, fmi2Error, "logStatusError", "fmi2GetFMUstate: the facade gave no state");
        s->mode = mode; /* a failed snapshot changes nothing */
        return fmi2Error;
    }
    py.GILState_Release(g);
    w = (ShimState *)*FMUstate; /* FMI: a given state is overwritten */
    if (w) drop_state(w);
    else if (!(w = calloc(1, sizeof *w))) { g = py.GILState_Ensure(); py.DecRef(r); py.GILState_Release(g); return fmi2Error; }
    w->mode = mode;
    w->state = r;
    *FMUstate = w;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    Shim *s = SHIM(c);
    ShimState *w = (ShimState *)FMUstate;
    fmi2Status st;
    int g;
    if (!pyfmu_allowed(s, F_SetFMUstate, "fmi2SetFMUstate")) return fmi2Error;
    if (!w || !w->state) return fmi2Error;
    g = py.GILState_Ensure();
    st = pyfmu_result(s, py.CallMethod(s->obj, "set_state", "O", w->state), "fmi2SetFMUstate");
    py.GILState_Release(g);
    if (st <= fmi2Warning) s->mode = w->mode;
    return st;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)c;
    if (!FMUstate || !*FMUstate) return fmi2OK;
    drop_state((ShimState *)*FMUstate);
    free(*FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    Shim *s = SHIM(c);
    ShimState *w = (ShimState *)FMUstate;
    int g;
    if (!pyfmu_allowed(s, F_SerializeFMUstate, "fmi2SerializedFMUstateSize")) return fmi2Error;
    if (!w || !w->state || !size) return fmi2Error;
    g = py.GILState_Ensure();
    *size = (size_t)py.BytesSize(w->state) + 1;
    py.GILState_Release(g);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    Shim *s = SHIM(c);
    ShimState *w = (ShimState *)FMUstate;
    size_t n;
    int g;
    if (!pyfmu_allowed(s, F_SerializeFMUstate, "fmi2SerializeFMUstate")) return fmi2Error;
    if (!w || !w->state || !serializedState) return fmi2Error;
    g = py.GILState_Ensure();
    n = (size_t)py.BytesSize(w->state);
    if (size == n + 1) {
        serializedState[0] = (fmi2Byte)w->mode;
        memcpy(serializedState + 1, py.BytesAsString(w->state), n);
    }
    py.GILState_Release(g);
    if (size != n + 1) {
        pyfmu_log(s, fmi2Error, "logStatusError", "fmi2SerializeFMUstate: size %zu, expected %zu", size, n + 1);
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    Shim *s = SHIM(c);
    ShimState *w;
    int g;
    if (!pyfmu_allowed(s, F_DeSerializeFMUstate, "fmi2DeSerializeFMUstate")) return fmi2Error;
    if (!serializedState || size < 2 || !FMUstate || (unsigned char)serializedState[0] > S_TERMINATED) {
        pyfmu_log(s, fmi2Error, "logStatusError", "fmi2DeSerializeFMUstate: not a serialized state of %s", MID);
        return fmi2Error;
    }
    w = calloc(1, sizeof *w);
    if (!w) return fmi2Error;
    w->mode = (Mode)(unsigned char)serializedState[0];
    g = py.GILState_Ensure();
    w->state = py.BytesFromStringAndSize((const char *)serializedState + 1, (ptrdiff_t)(size - 1));
    if (!w->state) py.ErrClear();
    py.GILState_Release(g);
    if (!w->state) { free(w); return fmi2Error; }
    *FMUstate = w;
    return fmi2OK;
}
