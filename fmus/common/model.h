/*
 * Contract between the generic FMI 2.0 glue shared by every native FMU of the
 * project and a model (structured like the Modelica Reference FMUs: the glue
 * is written once, each model supplies config.h and model.c).
 *
 * The glue, one responsibility per file:
 *   fmi2Functions.c  the FMI 2.0 adapter: the state machine (one mask of allowed
 *                    states per function, in one table), argument checks,
 *                    logging, get/set of every type from one macro
 *   variables.c      get/set by value reference: the parameters from the table
 *                    generated from the modelDescription, the rest from model.c
 *   solver.c         time: RK4 on equal sub-steps for Co-Simulation, the time
 *                    events of Model Exchange
 *   fmustate.c       the FMU state: a byte copy of the snapshot, serialized with
 *                    a checksum
 *
 * config.h (per model) must define
 *   MODEL_IDENTIFIER      the FMI modelIdentifier (bare token)
 *   NX                    number of continuous states (may be 0)
 *   HAS_MODEL_EXCHANGE    1 if the FMU also offers Model Exchange
 *   ModelData             POD struct holding every parameter, input, state,
 *                         output and discrete memory of the model (no pointers:
 *                         the FMU state is a byte copy of it), with the
 *                         parameters in a member `Params p`
 * The build generates fmu_variables.h from the modelDescription (VR_<name>,
 * START_/MIN_/MAX_<name>, the struct Params and the parameter lists
 * FMU_PARAMETERS_<Type>) and fmu_guid.h with MODEL_GUID (a hash of the sources).
 */
#ifndef SERVOAXIS_MODEL_H
#define SERVOAXIS_MODEL_H

#include <stddef.h>
#include "fmi2Functions.h"
#include "config.h"

#if NX > 0
#define NX_ALLOC NX
#else
#define NX_ALLOC 1
#endif

typedef enum { MS_Instantiated, MS_InitializationMode, MS_EventMode,
               MS_ContinuousTimeMode, MS_StepComplete, MS_Terminated,
               MS_Error } ModelState;

typedef struct {
    /* bookkeeping (restored with the FMU state as well) */
    double time;
    double startTime;
    double stopTime;
    int stopTimeDefined;
    ModelState state;
    int isCoSimulation;
    int isDirtyValues;           /* outputs must be recomputed before GetX */
    int newDiscreteStatesNeeded;
    int nextEventTimeDefined;
    double nextEventTime;
    ModelData d;                 /* everything of the model */
} ModelSnapshot;

typedef struct {
    ModelSnapshot s;
    /* not part of the FMU state */
    char *instanceName;
    fmi2CallbackFunctions cb;
    int loggingOn;
    int logCategories;          /* bit mask, see LOG_* */
} ModelInstance;

enum { LOG_EVENTS = 1, LOG_STATUS_ERROR = 2, LOG_STATUS_WARNING = 4, LOG_ALL = 8 };

/* result of a get/set of one variable */
enum { VAR_OK = 0, VAR_UNKNOWN = 1, VAR_NOT_SETTABLE = 2, VAR_OUT_OF_RANGE = 3 };

/* ---- logging helper for model.c ------------------------------------ */
void logError(ModelInstance *comp, const char *fmt, ...);
void logEvent(ModelInstance *comp, const char *fmt, ...);

/* ---- functions every model.c implements ---------------------------- */
/* start values of the inputs and of the model's own memory (called by
 * fmi2Instantiate and fmi2Reset after the snapshot was zeroed and the
 * parameters were set to their start values) */
void model_set_start_values(ModelData *d);
/* exit of initialization mode: compute derived parameters, initial states,
 * first sample of discrete outputs; return 0 on success */
int model_initialize(ModelInstance *comp, double t);
/* get/set of the inputs, outputs and locals by value reference (parameters are
 * handled by variables.c); return VAR_OK or VAR_UNKNOWN. An output that is
 * refused by model_set_* but found by model_get_* is reported as not settable. */
int model_get_real(ModelInstance *comp, fmi2ValueReference vr, double *value);
int model_set_real(ModelInstance *comp, fmi2ValueReference vr, double value);
int model_get_integer(ModelInstance *comp, fmi2ValueReference vr, int *value);
int model_set_integer(ModelInstance *comp, fmi2ValueReference vr, int value);
int model_get_boolean(ModelInstance *comp, fmi2ValueReference vr, int *value);
int model_set_boolean(ModelInstance *comp, fmi2ValueReference vr, int value);
/* continuous states */
void model_get_states(const ModelData *d, double x[]);
void model_set_states(ModelData *d, const double x[]);
void model_get_nominals(const ModelData *d, double nominal[]);
/* dx = f(t, x, inputs, parameters); may update solver warm-start memory in d */
void model_derivatives(ModelData *d, double t, const double x[], double dx[]);
/* recompute every continuous output from the current states and inputs */
void model_update_outputs(ModelData *d, double t);
/* Co-Simulation: called at the start of fmi2DoStep (inputs are those valid
 * over [t, t+h]) and to choose the number of RK4 sub-steps for the step */
void model_begin_step(ModelData *d, double t, double h);
int model_substeps(ModelData *d, double t, double h);
/* sample the discrete outputs (sensors) at a communication point or time event */
void model_sample(ModelData *d, double t);
/* Model Exchange: handle a time event at t (sample if due); returns the next
 * event time or a negative number if there is none */
double model_event_update(ModelData *d, double t);
/* next event time after initialization (ME) or negative */
double model_first_event(ModelData *d, double t);

#endif
