/*
 * The FMI 2.0 adapter (Model Exchange and Co-Simulation in one binary),
 * shared by every native FMU of the project: the state machine, argument
 * checks and logging, mapped onto variables.c (get/set), solver.c (time) and
 * fmustate.c (FMU state). The model itself is <Model>/model.c (see model.h).
 *
 * Every function that takes an instance checks, before anything else, the
 * states it may be called in: one mask per function, all in the table
 * FMI2_CALLS below (the masks of the FMI 2.0 standard's state machine, as in
 * the Modelica Reference FMUs, plus the interface - ME or CS - a function
 * belongs to). A call in another state is refused with fmi2Error and a
 * logged message naming the function, the state and the allowed states, and
 * leaves the instance in the error state.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>

#include "model.h"
#include "variables.h"
#include "solver.h"
#include "fmustate.h"
#include "fmu_guid.h"

#define STR_(x) #x
#define STR(x) STR_(x)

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

/* ------------------------------------------------------------------ */
/* the state machine: which function may be called in which state        */
/* ------------------------------------------------------------------ */

#define S_INST   (1u << MS_Instantiated)
#define S_INIT   (1u << MS_InitializationMode)
#define S_EVENT  (1u << MS_EventMode)
#define S_CONT   (1u << MS_ContinuousTimeMode)
#define S_STEP   (1u << MS_StepComplete)
#define S_TERM   (1u << MS_Terminated)
#define S_ERROR  (1u << MS_Error)
#define S_ANY    (S_INST | S_INIT | S_EVENT | S_CONT | S_STEP | S_TERM | S_ERROR)
#define S_NEVER  0u   /* fmi2CancelStep: only while fmi2DoStep is pending, which it never is */

#define IF_ME     1u   /* the function belongs to Model Exchange ... */
#define IF_CS     2u   /* ... to Co-Simulation */
#define IF_BOTH   (IF_ME | IF_CS)

/* X(function, allowed states, interfaces) */
#define FMI2_CALLS(X)                                                                           \
    X(SetDebugLogging,                S_ANY,                                                IF_BOTH) \
    X(FreeInstance,                   S_ANY,                                                IF_BOTH) \
    X(SetupExperiment,                S_INST,                                               IF_BOTH) \
    X(EnterInitializationMode,        S_INST,                                               IF_BOTH) \
    X(ExitInitializationMode,         S_INIT,                                               IF_BOTH) \
    X(Terminate,                      S_EVENT | S_CONT | S_STEP,                            IF_BOTH) \
    X(Reset,                          S_ANY,                                                IF_BOTH) \
    X(GetReal,                        S_INIT | S_EVENT | S_CONT | S_STEP | S_TERM | S_ERROR, IF_BOTH) \
    X(GetInteger,                     S_INIT | S_EVENT | S_CONT | S_STEP | S_TERM | S_ERROR, IF_BOTH) \
    X(GetBoolean,                     S_INIT | S_EVENT | S_CONT | S_STEP | S_TERM | S_ERROR, IF_BOTH) \
    X(GetString,                      S_INIT | S_EVENT | S_CONT | S_STEP | S_TERM | S_ERROR, IF_BOTH) \
    X(SetReal,                        S_INST | S_INIT | S_EVENT | S_CONT | S_STEP,          IF_BOTH) \
    X(SetInteger,                     S_INST | S_INIT | S_EVENT | S_STEP,                   IF_BOTH) \
    X(SetBoolean,                     S_INST | S_INIT | S_EVENT | S_STEP,                   IF_BOTH) \
    X(SetString,                      S_INST | S_INIT | S_EVENT | S_STEP,                   IF_BOTH) \
    X(GetFMUstate,                    S_ANY,                                                IF_BOTH) \
    X(SetFMUstate,                    S_ANY,                                                IF_BOTH) \
    X(FreeFMUstate,                   S_ANY,                                                IF_BOTH) \
    X(SerializedFMUstateSize,         S_ANY,                                                IF_BOTH) \
    X(SerializeFMUstate,              S_ANY,                                                IF_BOTH) \
    X(DeSerializeFMUstate,            S_ANY,                                                IF_BOTH) \
    X(GetDirectionalDerivative,       S_INIT | S_EVENT | S_CONT | S_STEP | S_TERM | S_ERROR, IF_BOTH) \
    X(EnterEventMode,                 S_EVENT | S_CONT,                                     IF_ME) \
    X(NewDiscreteStates,              S_EVENT,                                              IF_ME) \
    X(EnterContinuousTimeMode,        S_EVENT,                                              IF_ME) \
    X(CompletedIntegratorStep,        S_CONT,                                               IF_ME) \
    X(SetTime,                        S_EVENT | S_CONT,                                     IF_ME) \
    X(SetContinuousStates,            S_CONT,                                               IF_ME) \
    X(GetDerivatives,                 S_EVENT | S_CONT | S_TERM | S_ERROR,                  IF_ME) \
    X(GetEventIndicators,             S_INIT | S_EVENT | S_CONT | S_TERM | S_ERROR,         IF_ME) \
    X(GetContinuousStates,            S_INIT | S_EVENT | S_CONT | S_TERM | S_ERROR,         IF_ME) \
    X(GetNominalsOfContinuousStates,  S_INST | S_EVENT | S_CONT | S_TERM | S_ERROR,         IF_ME) \
    X(SetRealInputDerivatives,        S_INST | S_INIT | S_STEP,                             IF_CS) \
    X(GetRealOutputDerivatives,       S_STEP | S_TERM | S_ERROR,                            IF_CS) \
    X(DoStep,                         S_STEP,                                               IF_CS) \
    X(CancelStep,                     S_NEVER,                                              IF_CS) \
    X(GetStatus,                      S_STEP | S_TERM,                                      IF_CS) \
    X(GetRealStatus,                  S_STEP | S_TERM,                                      IF_CS) \
    X(GetIntegerStatus,               S_STEP | S_TERM,                                      IF_CS) \
    X(GetBooleanStatus,               S_STEP | S_TERM,                                      IF_CS) \
    X(GetStringStatus,                S_STEP | S_TERM,                                      IF_CS)

#define CALL_ID(f, states, interfaces) CALL_##f,
enum { FMI2_CALLS(CALL_ID) N_CALLS };

#define CALL_ROW(f, states, interfaces) { "fmi2" #f, states, interfaces },
static const struct { const char *name; unsigned states, interfaces; } CALLS[N_CALLS] = { FMI2_CALLS(CALL_ROW) };

static const char *const STATE_NAMES[] = {
    "instantiated", "initializationMode", "eventMode", "continuousTimeMode", "stepComplete",
    "terminated", "error"
};

/* may function `id` be called on `comp` now? If not, log why and enter the error state */
static int allowed(ModelInstance *comp, int id)
{
    unsigned states = CALLS[id].states;
    unsigned interface = comp->s.isCoSimulation ? IF_CS : IF_ME;
    char list[160] = "";
    int i;
    if (!(CALLS[id].interfaces & interface)) {
        logError(comp, "%s: not a function of %s", CALLS[id].name,
                 comp->s.isCoSimulation ? "Co-Simulation" : "Model Exchange");
        comp->s.state = MS_Error;
        return 0;
    }
    if ((states >> comp->s.state) & 1u) {
        logCall(comp, "%s", CALLS[id].name);
        return 1;
    }
    for (i = 0; i <= MS_Error; i++) {
        if ((states >> i) & 1u) {
            if (list[0]) strcat(list, ", ");
            strcat(list, STATE_NAMES[i]);
        }
    }
    logError(comp, "%s: not allowed in state '%s' (allowed: %s)", CALLS[id].name,
             STATE_NAMES[comp->s.state], list[0] ? list : "none, fmi2DoStep never returns fmi2Pending");
    comp->s.state = MS_Error;
    return 0;
}

/* the first statement of every function that takes an instance */
#define BEGIN(f)                                    \
    ModelInstance *comp = (ModelInstance *)c;       \
    if (!comp || !allowed(comp, CALL_##f)) return fmi2Error;

static fmi2Status nullArgument(ModelInstance *comp, const char *f, const char *arg)
{
    logError(comp, "%s: argument %s is NULL", f, arg);
    return fmi2Error;
}

#define NOT_NULL(f, arg) if (!(arg)) return nullArgument(comp, "fmi2" #f, #arg);

/* ------------------------------------------------------------------ */
/* instances                                                            */
/* ------------------------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                               size_t nCategories, const fmi2String categories[])
{
    size_t i;
    BEGIN(SetDebugLogging)
    if (nCategories > 0) NOT_NULL(SetDebugLogging, categories)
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
    parameters_set_start(&comp->s.d.p);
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
    if (fmuType != fmi2CoSimulation && fmuType != fmi2ModelExchange) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                          "fmi2Instantiate: unknown fmuType %d", (int)fmuType);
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
    if (!comp || !allowed(comp, CALL_FreeInstance)) return;
    free(comp->instanceName);
    free(comp);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    BEGIN(SetupExperiment)
    (void)toleranceDefined; (void)tolerance;
    comp->s.startTime = startTime;
    comp->s.time = startTime;
    comp->s.stopTimeDefined = stopTimeDefined ? 1 : 0;
    comp->s.stopTime = stopTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BEGIN(EnterInitializationMode)
    comp->s.state = MS_InitializationMode;
    comp->s.isDirtyValues = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BEGIN(ExitInitializationMode)
    if (model_initialize(comp, comp->s.time) != 0) {
        comp->s.state = MS_Error;
        return fmi2Error;
    }
    comp->s.isDirtyValues = 0;
    solver_first_event(comp);
    comp->s.state = comp->s.isCoSimulation ? MS_StepComplete : MS_EventMode;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    BEGIN(Terminate)
    comp->s.state = MS_Terminated;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    BEGIN(Reset)
    resetSnapshot(comp);
    return fmi2OK;
}

/* ------------------------------------------------------------------ */
/* get / set: one definition per direction for all four types            */
/* ------------------------------------------------------------------ */

static void refresh(ModelInstance *comp)
{
    if (comp->s.isDirtyValues && comp->s.state != MS_Instantiated &&
        comp->s.state != MS_InitializationMode) {
        model_update_outputs(&comp->s.d, comp->s.time);
        comp->s.isDirtyValues = 0;
    }
}

static fmi2Status getFailed(ModelInstance *comp, const char *f, fmi2ValueReference vr)
{
    logError(comp, "%s: unknown value reference %u", f, vr);
    return fmi2Error;
}

static fmi2Status setFailed(ModelInstance *comp, const char *f, fmi2ValueReference vr, int rc)
{
    if (rc == VAR_UNKNOWN) logError(comp, "%s: unknown value reference %u", f, vr);
    else if (rc == VAR_NOT_SETTABLE) logError(comp, "%s: variable %u cannot be set now", f, vr);
    else logError(comp, "%s: value of variable %u out of range", f, vr);
    return fmi2Error;
}

#define AS_IS(v) (v)
#define AS_BOOLEAN(v) ((v) ? fmi2True : fmi2False)

/* fmi2Get<T>: outputs recomputed first if inputs or states changed */
#define FMI2_GET(T, FmiT, convert)                                                     \
fmi2Status fmi2Get##T(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, FmiT value[]) \
{                                                                                      \
    size_t i;                                                                          \
    BEGIN(Get##T)                                                                      \
    if (nvr == 0) return fmi2OK;                                                       \
    NOT_NULL(Get##T, vr)                                                               \
    NOT_NULL(Get##T, value)                                                            \
    refresh(comp);                                                                     \
    for (i = 0; i < nvr; i++) {                                                        \
        FmiT v;                                                                        \
        if (variable_get_##T(comp, vr[i], &v) != VAR_OK)                               \
            return getFailed(comp, "fmi2Get" #T, vr[i]);                               \
        value[i] = convert(v);                                                         \
    }                                                                                  \
    return fmi2OK;                                                                     \
}

/* fmi2Set<T>: every value checked (settable now, in range) as it is set */
#define FMI2_SET(T, FmiT, convert)                                                     \
fmi2Status fmi2Set##T(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const FmiT value[]) \
{                                                                                      \
    size_t i;                                                                          \
    BEGIN(Set##T)                                                                      \
    if (nvr == 0) return fmi2OK;                                                       \
    NOT_NULL(Set##T, vr)                                                               \
    NOT_NULL(Set##T, value)                                                            \
    for (i = 0; i < nvr; i++) {                                                        \
        int rc = variable_set_##T(comp, vr[i], convert(value[i]));                     \
        if (rc != VAR_OK) return setFailed(comp, "fmi2Set" #T, vr[i], rc);             \
    }                                                                                  \
    comp->s.isDirtyValues = 1;                                                         \
    return fmi2OK;                                                                     \
}

FMI2_GET(Real, fmi2Real, AS_IS)
FMI2_GET(Integer, fmi2Integer, AS_IS)
FMI2_GET(Boolean, fmi2Boolean, AS_BOOLEAN)
FMI2_GET(String, fmi2String, AS_IS)
FMI2_SET(Real, fmi2Real, AS_IS)
FMI2_SET(Integer, fmi2Integer, AS_IS)
FMI2_SET(Boolean, fmi2Boolean, AS_BOOLEAN)
FMI2_SET(String, fmi2String, AS_IS)

/* ------------------------------------------------------------------ */
/* FMU state                                                            */
/* ------------------------------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    BEGIN(GetFMUstate)
    NOT_NULL(GetFMUstate, FMUstate)
    return fmustate_get(comp, FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    BEGIN(SetFMUstate)
    NOT_NULL(SetFMUstate, FMUstate)
    return fmustate_set(comp, FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    BEGIN(FreeFMUstate)
    if (FMUstate) fmustate_free(FMUstate);
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    BEGIN(SerializedFMUstateSize)
    (void)FMUstate;
    NOT_NULL(SerializedFMUstateSize, size)
    *size = fmustate_serialized_size();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    BEGIN(SerializeFMUstate)
    NOT_NULL(SerializeFMUstate, FMUstate)
    NOT_NULL(SerializeFMUstate, serializedState)
    return fmustate_serialize(comp, FMUstate, serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size, fmi2FMUstate *FMUstate)
{
    BEGIN(DeSerializeFMUstate)
    NOT_NULL(DeSerializeFMUstate, serializedState)
    NOT_NULL(DeSerializeFMUstate, FMUstate)
    return fmustate_deserialize(comp, serializedState, size, FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    BEGIN(GetDirectionalDerivative)
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    logError(comp, "fmi2GetDirectionalDerivative is not supported (providesDirectionalDerivative=false)");
    return fmi2Error;
}

/* ------------------------------------------------------------------ */
/* Model Exchange                                                       */
/* ------------------------------------------------------------------ */

static fmi2Status wrongSize(ModelInstance *comp, const char *f, size_t n, int expected)
{
    logError(comp, "%s: %lu values, the model has %d", f, (unsigned long)n, expected);
    return fmi2Error;
}

#define CHECK_NX(f, array, n)                                                    \
    if ((n) != NX) return wrongSize(comp, "fmi2" #f, (n), NX);                   \
    if ((n) > 0) NOT_NULL(f, array)

fmi2Status fmi2EnterEventMode(fmi2Component c)
{
    BEGIN(EnterEventMode)
    comp->s.state = MS_EventMode;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo)
{
    BEGIN(NewDiscreteStates)
    NOT_NULL(NewDiscreteStates, eventInfo)
    solver_event_update(comp);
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
    BEGIN(EnterContinuousTimeMode)
    comp->s.state = MS_ContinuousTimeMode;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation)
{
    BEGIN(CompletedIntegratorStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    NOT_NULL(CompletedIntegratorStep, enterEventMode)
    NOT_NULL(CompletedIntegratorStep, terminateSimulation)
    *enterEventMode = fmi2False;     /* no state events; time events are scheduled */
    *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time)
{
    BEGIN(SetTime)
    comp->s.time = time;
    comp->s.isDirtyValues = 1;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx)
{
    BEGIN(SetContinuousStates)
    CHECK_NX(SetContinuousStates, x, nx)
    model_set_states(&comp->s.d, x);
    comp->s.isDirtyValues = 1;
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx)
{
    double x[NX_ALLOC];
    BEGIN(GetDerivatives)
    CHECK_NX(GetDerivatives, derivatives, nx)
    model_get_states(&comp->s.d, x);
    model_derivatives(&comp->s.d, comp->s.time, x, derivatives);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni)
{
    BEGIN(GetEventIndicators)
    (void)eventIndicators;
    if (ni != 0) return wrongSize(comp, "fmi2GetEventIndicators", ni, 0);
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx)
{
    BEGIN(GetContinuousStates)
    CHECK_NX(GetContinuousStates, x, nx)
    model_get_states(&comp->s.d, x);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx)
{
    BEGIN(GetNominalsOfContinuousStates)
    CHECK_NX(GetNominalsOfContinuousStates, x_nominal, nx)
    model_get_nominals(&comp->s.d, x_nominal);
    return fmi2OK;
}

/* ------------------------------------------------------------------ */
/* Co-Simulation                                                        */
/* ------------------------------------------------------------------ */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    BEGIN(SetRealInputDerivatives)
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    logError(comp, "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs=false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    BEGIN(GetRealOutputDerivatives)
    (void)vr; (void)order; (void)value;
    if (nvr == 0) return fmi2OK;
    logError(comp, "fmi2GetRealOutputDerivatives is not supported (maxOutputDerivativeOrder=0)");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    double t = currentCommunicationPoint, h = communicationStepSize;
    BEGIN(DoStep)
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!(h > 0.0)) {
        logError(comp, "fmi2DoStep: communication step size must be > 0 (is %g)", h);
        return fmi2Error;
    }
    if (fabs(t - comp->s.time) > 1e-9 * (1.0 + fabs(t))) {
        logError(comp, "fmi2DoStep: currentCommunicationPoint %.17g does not match the FMU time %.17g",
                 t, comp->s.time);
        return fmi2Error;
    }
    solver_do_step(comp, t, h);
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    BEGIN(CancelStep)   /* refused in every state */
    return fmi2Error;
}

/* the five fmi2Get*Status functions below are near copies, deliberately: the FMI API's
 * one function per call and type, each with its own state mask (BEGIN) and answer, as the
 * Reference FMUs write them */
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    BEGIN(GetStatus)
    (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    BEGIN(GetRealStatus)
    NOT_NULL(GetRealStatus, value)
    if (s == fmi2LastSuccessfulTime) { *value = comp->s.time; return fmi2OK; }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    BEGIN(GetIntegerStatus)
    (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    BEGIN(GetBooleanStatus)
    NOT_NULL(GetBooleanStatus, value)
    if (s == fmi2Terminated) { *value = fmi2False; return fmi2OK; }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    BEGIN(GetStringStatus)
    (void)s; (void)value;
    return fmi2Discard;
}
