/*
 * Generic FMI 2.0 glue shared by every native FMU of the project
 * (structured like the Modelica Reference FMUs: this header plus
 * fmi2Functions.c are written once; each model supplies config.h and model.c).
 *
 * config.h (per model) must define
 *   MODEL_IDENTIFIER      the FMI modelIdentifier (bare token)
 *   NX                    number of continuous states (may be 0)
 *   HAS_MODEL_EXCHANGE    1 if the FMU also offers Model Exchange
 *   ModelData             POD struct holding every parameter, input, state,
 *                         output and discrete memory of the model (no pointers:
 *                         the FMU state is a byte copy of it)
 * The build generates fmu_guid.h with MODEL_GUID (a hash of the sources).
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

/* ---- logging helper for model.c ------------------------------------ */
void logError(ModelInstance *comp, const char *fmt, ...);
void logEvent(ModelInstance *comp, const char *fmt, ...);

/* ---- functions every model.c implements ---------------------------- */
/* start values of every variable (called by fmi2Instantiate and fmi2Reset) */
void model_set_start_values(ModelData *d);
/* exit of initialization mode: compute derived parameters, initial states,
 * first sample of discrete outputs; return 0 on success */
int model_initialize(ModelInstance *comp, double t);
/* get/set by value reference; return 0 ok, 1 unknown vr, 2 not settable */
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
