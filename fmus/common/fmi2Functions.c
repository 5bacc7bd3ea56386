/*
 * Generic FMI 2.0 implementation (Model Exchange and Co-Simulation in one
 * binary), shared by every native FMU of the project.  The model-specific
 * part lives in <Model>/model.c and <Model>/config.h (see model.h).
 *
 * - FMU state = a byte copy of ModelSnapshot (plain data, no pointers), so
 *   fmi2GetFMUstate / fmi2SetFMUstate and (de)serialization restore the model,
 *   including its noise generators, bit-identically.
 * - Co-Simulation integrates the model's equations with classic RK4 on
 *   equal sub-steps (the model chooses their number per communication step).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>

#include "model.h"
#include "fmu_guid.h"

#define STR_(x) #x
#define STR(x) STR_(x)

#define SERIAL_MAGIC 0x53415846u /* "SAXF" */

/* ------------------------------------------------------------------ */
/* logging                                                              */
/* ------------------------------------------------------------------ */

static void vlog(ModelInstance *comp, fmi2Status status, const char *category,
                 const char *fmt, va_list ap)
{
    char buf[1024];
    if (!comp || !comp->cb.logger) return;
    vsnprintf(buf, sizeof buf, fmt, ap);
    comp->cb.logger(comp->cb.componentEnvironment, comp->instanceName, status,
                    category, "%s", buf);
}

void logError(ModelInstance *comp, const char *fmt, ...)
{
    va_list ap;
    if (!comp) return;
    va_start(ap, fmt);
    vlog(comp, fmi2Error, "logStatusError", fmt, ap);
    va_end(ap);
}

void logEvent(ModelInstance *comp, const char *fmt, ...)
{
    va_list ap;
    if (!comp || !comp->loggingOn || !(comp->logCategories & (LOG_EVENTS | LOG_ALL))) return;
    va_start(ap, fmt);
    vlog(comp, fmi2OK, "logEvents", fmt, ap);
    va_end(ap);
}

static void logCall(ModelInstance *comp, const char *fmt, ...)
{
    va_list ap;
    if (!comp || !comp->loggingOn || !(comp->logCategories & LOG_ALL)) return;
    va_start(ap, fmt);
    vlog(comp, fmi2OK, "logAll", fmt, ap);
    va_end(ap);
}

#define COMP ModelInstance *comp = (ModelInstance *)c; \
    if (!comp) return fmi2Error;

static fmi2Status invalidState(ModelInstance *comp, const char *f)
{
    logError(comp, "%s: illegal call in the current state", f);
    comp->s.state = MS_Error;
    return fmi2Error;
}

static int allowed(ModelInstance *comp, unsigned mask)
{
    return (mask >> comp->s.state) & 1u;
}

#define M_INST   (1u << MS_Instantiated)
#define M_INIT   (1u << MS_InitializationMode)
#define M_EVENT  (1u << MS_EventMode)
#define M_CONT   (1u << MS_ContinuousTimeMode)
#define M_STEP   (1u << MS_StepComplete)
#define M_TERM   (1u << MS_Terminated)
#define M_ERROR  (1u << MS_Error)
#define M_ANY    (M_INST | M_INIT | M_EVENT | M_CONT | M_STEP | M_TERM | M_ERROR)

#define ASSERT_STATE(f, mask) if (!allowed(comp, (mask))) return invalidState(comp, f);

/* ------------------------------------------------------------------ */
/* common functions                                                     */
/* ------------------------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                               size_t nCategories, const fmi2String categories[])
{
    size_t i;
    COMP
    comp->loggingOn = loggingOn ? 1 : 0;
    comp->logCategories = 0;
    if (nCategories == 0) {
        comp->logCategories = LOG_EVENTS | LOG_STATUS_ERROR | LOG_STATUS_WARNING;
    }
    for (i = 0; i < nCategories; i++) {
        if (!categories[i]) continue;
        if (!strcmp(categories[i], "logEvents")) comp->logCategories |= LOG_EVENTS;
        else if (!strcmp(categories[i], "logStatusError")) comp->logCategories |= LOG_STATUS_ERROR;
        else if (!strcmp(categories[i], "logStatusWarning")) comp->logCategories |= LOG_STATUS_WARNING;
        else if (!strcmp(categories[i], "logAll")) comp->logCategories |= LOG_ALL;
        else {
            logError(comp, "fmi2SetDebugLogging: unknown category '%s'", categories[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

static void resetSnapshot(ModelInstance *comp)
{
    int cs = comp->s.isCoSimulation;
    memset(&comp->s, 0, sizeof comp->s);
    comp->s.isCoSimulation = cs;
    comp->s.state = MS_Instantiated;
    comp->s.isDirtyValues = 1;
    model_set_start_values(&comp->s.d);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                              fmi2String fmuGUID, fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    ModelInstance *comp;
    (void)fmuResourceLocation; (void)visible;

    if (!functions || !functions->logger) return NULL;

    if (!instanceName || !*instanceName) {
        functions->logger(functions->componentEnvironment, "?", fmi2Error, "logStatusError",
                          "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "fmi2Instantiate: wrong GUID %s, expected %s", fmuGUID ? fmuGUID : "(null)",
                          MODEL_GUID);
        return NULL;
    }
#if !HAS_MODEL_EXCHANGE
    if (fmuType == fmi2ModelExchange) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "fmi2Instantiate: " STR(MODEL_IDENTIFIER) " supports Co-Simulation only");
        return NULL;
    }
#endif
    comp = (ModelInstance *)calloc(1, sizeof(ModelInstance));
    if (!comp) return NULL;
    comp->instanceName = (char *)malloc(strlen(instanceName) + 1);
    if (!comp->instanceName) { free(comp); return NULL; }
    strcpy(comp->instanceName, instanceName);
    comp->cb = *functions;
    comp->loggingOn = loggingOn ? 1 : 0;
    comp->logCategories = LOG_EVENTS | LOG_STATUS_ERROR | LOG_STATUS_WARNING;
    comp->s.isCoSimulation = (fmuType == fmi2CoSimulation);
    resetSnapshot(comp);
    logCall(comp, "fmi2Instantiate");
    return comp;
}

void fmi2FreeInstance(fmi2Component c)
{
    ModelInstance *comp = (ModelInstance *)c;
    if (!comp) return;
    free(comp->instanceName);
    free(comp);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    COMP
    (void)toleranceDefined; (void)tolerance;
    ASSERT_STATE("fmi2SetupExperiment", M_INST)
    comp->s.startTime = startTime;
    comp->s.time = startTime;
    comp->s.stopTimeDefined = stopTimeDefined ? 1 : 0;
    comp->s.stopTime = stopTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    COMP
    ASSERT_STATE("fmi2EnterInitializationMode", M_INST)
    comp->s.state = MS_InitializationMode;
    comp->s.isDirtyValues = 1;
    return fmi2OK;
}

static void scheduleFirstEvent(ModelInstance *comp)
{
    double te = model_first_event(&comp->s.d, comp->s.time);
    comp->s.nextEventTimeDefined = te >= 0.0;
    comp->s.nextEventTime = te >= 0.0 ? te : 0.0;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    COMP
    ASSERT_STATE("fmi2ExitInitializationMode", M_INIT)
    if (model_initialize(comp, comp->s.time) != 0) {
        comp->s.state = MS_Error;
        return fmi2Error;
    }
    comp->s.isDirtyValues = 0;
    scheduleFirstEvent(comp);
    comp->s.state = comp->s.isCoSimulation ? MS_StepComplete : MS_EventMode;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    COMP
    ASSERT_STATE("fmi2Terminate", M_EVENT | M_CONT | M_STEP | M_ERROR)
    comp->s.state = MS_Terminated;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    COMP
    resetSnapshot(comp);
    return fmi2OK;
}

static void refresh(ModelInstance *comp)
{
    if (comp->s.isDirtyValues && comp->s.state != MS_Instantiated &&
        comp->s.state != MS_InitializationMode) {
        model_update_outputs(&comp->s.d, comp->s.time);
        comp->s.isDirtyValues = 0;
    }
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    size_t i;
    COMP
    if (nvr > 0 && (!vr || !value)) return fmi2Error;
    refresh(comp);
    for (i = 0; i < nvr; i++) {
        if (model_get_real(comp, vr[i], &value[i]) != 0) {
            logError(comp, "fmi2GetReal: unknown value reference %u", vr[i]);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    size_t i;
    COMP
    if (nvr > 0 && (!vr || !value)) return fmi2Error;
    refresh(comp);
    for (i = 0; i < nvr; i++) {
        int v;
        if (model_get_integer(comp, vr[i], &v) != 0) {
            logError(comp, "fmi2GetInteger: unknown value reference %u", vr[i]);
            return fmi2Error;
        }
        value[i] = v;
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    size_t i;
    COMP
    if (nvr > 0 && (!vr || !value)) return fmi2Error;
    refresh(comp);
    for (i = 0; i < nvr; i++) {
        int v;
        if (model_get_boolean(comp, vr[i], &v) != 0) {
            logError(comp, "fmi2GetBoolean: unknown value reference %u", vr[i]);
            return fmi2Error;
        }
        value[i] = v ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    COMP
    (void)vr; (void)value;
    if (nvr > 0) {
        logError(comp, "fmi2GetString: the model has no String variables");
        return fmi2Error;
    }
    return fmi2OK;
}

static fmi2Status setResult(ModelInstance *comp, const char *f, fmi2ValueReference vr, int rc)
{
    if (rc == 1) logError(comp, "%s: unknown value reference %u", f, vr);
    else if (rc == 2) logError(comp, "%s: variable %u cannot be set now", f, vr);
    else if (rc != 0) logError(comp, "%s: value of variable %u out of range", f, vr);
    return rc == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    size_t i;
    COMP
    ASSERT_STATE("fmi2SetReal", M_INST | M_INIT | M_EVENT | M_CONT | M_STEP)
    if (nvr > 0 && (!vr || !value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        int rc = model_set_real(comp, vr[i], value[i]);
        if (rc) return setResult(comp, "fmi2SetReal", vr[i], rc);
    }
    if (nvr > 0) comp->s.isDirtyValues = 1;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    size_t i;
    COMP
    ASSERT_STATE("fmi2SetInteger", M_INST | M_INIT | M_EVENT | M_STEP)
    if (nvr > 0 && (!vr || !value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        int rc = model_set_integer(comp, vr[i], value[i]);
        if (rc) return setResult(comp, "fmi2SetInteger", vr[i], rc);
    }
    if (nvr > 0) comp->s.isDirtyValues = 1;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    size_t i;
    COMP
    ASSERT_STATE("fmi2SetBoolean", M_INST | M_INIT | M_EVENT | M_STEP)
    if (nvr > 0 && (!vr || !value)) return fmi2Error;
    for (i = 0; i < nvr; i++) {
        int rc = model_set_boolean(comp, vr[i], value[i] ? 1 : 0);
        if (rc) return setResult(comp, "fmi2SetBoolean", vr[i], rc);
    }
    if (nvr > 0) comp->s.isDirtyValues = 1;
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    COMP
    (void)vr; (void)value;
    if (nvr > 0) {
        logError(comp, "fmi2SetString: the model has no String variables");
        return fmi2Error;
    }
    return fmi2OK;
}

/* ------------------------------------------------------------------ */
/* FMU state                                                            */
/* ------------------------------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    ModelSnapshot *snap;
    COMP
    if (!FMUstate) return fmi2Error;
    snap = (ModelSnapshot *)*FMUstate;
    if (!snap) {
        snap = (ModelSnapshot *)malloc(sizeof(ModelSnapshot));
        if (!snap) { logError(comp, "fmi2GetFMUstate: out of memory"); return fmi2Error; }
        *FMUstate = snap;
    }
    memcpy(snap, &comp->s, sizeof(ModelSnapshot));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    COMP
    if (!FMUstate) return fmi2Error;
    {
        int cs = comp->s.isCoSimulation;
        memcpy(&comp->s, FMUstate, sizeof(ModelSnapshot));
        if (comp->s.isCoSimulation != cs) {
            logError(comp, "fmi2SetFMUstate: state belongs to another FMU type");
            comp->s.state = MS_Error;
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    COMP
    if (!FMUstate) return fmi2OK;
    free(*FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

typedef struct {
    unsigned int magic;
    unsigned int size;
    unsigned int checksum;
    unsigned int reserved;
} SerialHeader;

static unsigned int fnv1a(const unsigned char *p, size_t n)
{
    unsigned int h = 2166136261u;
    size_t i;
    for (i = 0; i < n; i++) { h ^= p[i]; h *= 16777619u; }
    return h;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    COMP
    (void)FMUstate;
    if (!size) return fmi2Error;
    *size = sizeof(SerialHeader) + sizeof(ModelSnapshot);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    SerialHeader h;
    COMP
    if (!FMUstate || !serializedState) return fmi2Error;
    if (size < sizeof(SerialHeader) + sizeof(ModelSnapshot)) {
        logError(comp, "fmi2SerializeFMUstate: buffer too small");
        return fmi2Error;
    }
    h.magic = SERIAL_MAGIC;
    h.size = (unsigned int)sizeof(ModelSnapshot);
    h.checksum = fnv1a((const unsigned char *)FMUstate, sizeof(ModelSnapshot));
    h.reserved = 0;
    memcpy(serializedState, &h, sizeof h);
    memcpy(serializedState + sizeof h, FMUstate, sizeof(ModelSnapshot));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate)
{
    SerialHeader h;
    ModelSnapshot *snap;
    COMP
    if (!serializedState || !FMUstate || size < sizeof h) return fmi2Error;
    memcpy(&h, serializedState, sizeof h);
    if (h.magic != SERIAL_MAGIC || h.size != sizeof(ModelSnapshot) ||
        size < sizeof h + sizeof(ModelSnapshot) ||
        fnv1a((const unsigned char *)serializedState + sizeof h, sizeof(ModelSnapshot)) != h.checksum) {
        logError(comp, "fmi2DeSerializeFMUstate: the data is not a state of this FMU");
        return fmi2Error;
    }
    snap = (ModelSnapshot *)*FMUstate;
    if (!snap) {
        snap = (ModelSnapshot *)malloc(sizeof(ModelSnapshot));
        if (!snap) return fmi2Error;
        *FMUstate = snap;
    }
    memcpy(snap, serializedState + sizeof h, sizeof(ModelSnapshot));
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    COMP
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    logError(comp, "fmi2GetDirectionalDerivative is not supported");
    return fmi2Error;
}

/* ------------------------------------------------------------------ */
/* Model Exchange                                                       */
/* ------------------------------------------------------------------ */

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    COMP
    ASSERT_STATE("fmi2EnterEventMode", M_EVENT | M_CONT)
    comp->s.state = MS_EventMode;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo)
{
    COMP
    ASSERT_STATE("fmi2NewDiscreteStates", M_EVENT)
    if (!eventInfo) return fmi2Error;
    {
        double te = model_event_update(&comp->s.d, comp->s.time);
        comp->s.nextEventTimeDefined = te >= 0.0;
        comp->s.nextEventTime = te >= 0.0 ? te : 0.0;
    }
    comp->s.isDirtyValues = 1;
    eventInfo->newDiscreteStatesNeeded = fmi2False;
    eventInfo->terminateSimulation = fmi2False;
    eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
    eventInfo->valuesOfContinuousStatesChanged = fmi2False;
    eventInfo->nextEventTimeDefined = comp->s.nextEventTimeDefined ? fmi2True : fmi2False;
    eventInfo->nextEventTime = comp->s.nextEventTime;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c)
{
    COMP
    ASSERT_STATE("fmi2EnterContinuousTimeMode", M_EVENT)
    comp->s.state = MS_ContinuousTimeMode;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    COMP
    (void)noSetFMUStatePriorToCurrentPoint;
    ASSERT_STATE("fmi2CompletedIntegratorStep", M_CONT)
    if (enterEventMode) *enterEventMode = fmi2False;
    if (terminateSimulation) *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    COMP
    ASSERT_STATE("fmi2SetTime", M_EVENT | M_CONT)
    comp->s.time = time;
    comp->s.isDirtyValues = 1;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    COMP
    ASSERT_STATE("fmi2SetContinuousStates", M_CONT)
    if (nx != NX || (nx > 0 && !x)) return fmi2Error;
#if NX > 0
    model_set_states(&comp->s.d, x);
#endif
    comp->s.isDirtyValues = 1;
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    COMP
    ASSERT_STATE("fmi2GetDerivatives", M_EVENT | M_CONT | M_TERM | M_ERROR)
    if (nx != NX || (nx > 0 && !derivatives)) return fmi2Error;
#if NX > 0
    {
        double x[NX_ALLOC];
        model_get_states(&comp->s.d, x);
        model_derivatives(&comp->s.d, comp->s.time, x, derivatives);
    }
#endif
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    COMP
    (void)eventIndicators;
    return ni == 0 ? fmi2OK : fmi2Error;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    COMP
    if (nx != NX || (nx > 0 && !x)) return fmi2Error;
#if NX > 0
    model_get_states(&comp->s.d, x);
#endif
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    COMP
    if (nx != NX || (nx > 0 && !x_nominal)) return fmi2Error;
#if NX > 0
    model_get_nominals(&comp->s.d, x_nominal);
#endif
    return fmi2OK;
}

/* ------------------------------------------------------------------ */
/* Co-Simulation                                                        */
/* ------------------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    COMP
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    logError(comp, "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs=false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    COMP
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    logError(comp, "fmi2GetRealOutputDerivatives is not supported (maxOutputDerivativeOrder=0)");
    return fmi2Error;
}

#if NX > 0
static void rk4(ModelData *d, double t, double h, int n)
{
    double x[NX_ALLOC], k1[NX_ALLOC], k2[NX_ALLOC], k3[NX_ALLOC], k4[NX_ALLOC], xt[NX_ALLOC];
    double dt = h / n;
    int i, j;
    model_get_states(d, x);
    for (i = 0; i < n; i++) {
        double ti = t + dt * i;
        model_derivatives(d, ti, x, k1);
        for (j = 0; j < NX; j++) xt[j] = x[j] + 0.5 * dt * k1[j];
        model_derivatives(d, ti + 0.5 * dt, xt, k2);
        for (j = 0; j < NX; j++) xt[j] = x[j] + 0.5 * dt * k2[j];
        model_derivatives(d, ti + 0.5 * dt, xt, k3);
        for (j = 0; j < NX; j++) xt[j] = x[j] + dt * k3[j];
        model_derivatives(d, ti + dt, xt, k4);
        for (j = 0; j < NX; j++) x[j] += dt / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
    }
    model_set_states(d, x);
}
#endif

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    double t, h;
    COMP
    (void)noSetFMUStatePriorToCurrentPoint;
    ASSERT_STATE("fmi2DoStep", M_STEP)
    t = currentCommunicationPoint;
    h = communicationStepSize;
    if (!(h > 0.0)) {
        logError(comp, "fmi2DoStep: communication step size must be > 0 (is %g)", h);
        return fmi2Error;
    }
    if (fabs(t - comp->s.time) > 1e-9 * (1.0 + fabs(t))) {
        logError(comp, "fmi2DoStep: currentCommunicationPoint %.17g does not match the FMU time %.17g",
                 t, comp->s.time);
        return fmi2Error;
    }
    model_begin_step(&comp->s.d, t, h);
#if NX > 0
    {
        int n = model_substeps(&comp->s.d, t, h);
        if (n < 1) n = 1;
        rk4(&comp->s.d, t, h, n);
    }
#endif
    comp->s.time = t + h;
    model_update_outputs(&comp->s.d, comp->s.time);
    model_sample(&comp->s.d, comp->s.time);
    comp->s.isDirtyValues = 0;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    COMP
    logError(comp, "fmi2CancelStep: fmi2DoStep never returns fmi2Pending");
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    COMP
    (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    COMP
    if (s == fmi2LastSuccessfulTime && value) { *value = comp->s.time; return fmi2OK; }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    COMP
    (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    COMP
    if (s == fmi2Terminated && value) { *value = fmi2False; return fmi2OK; }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    COMP
    (void)s; (void)value;
    return fmi2Discard;
}
