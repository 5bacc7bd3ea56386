/*
 * Get/set of one variable by value reference, per FMI type (variables.c).
 * Return VAR_OK, VAR_UNKNOWN, VAR_NOT_SETTABLE or VAR_OUT_OF_RANGE (model.h).
 */
#ifndef SERVOAXIS_VARIABLES_H
#define SERVOAXIS_VARIABLES_H

#include "model.h"

/* every parameter at the start value of the modelDescription */
void parameters_set_start(Params *p);

/* the same get/set per type as model_get_* / model_set_* in model.h, deliberately: those are a
 * model's own variables, these (variables.c) every variable, dispatching to the model's and then to
 * the parameters; one declaration per FMI type, as fmi2Functions.c calls them */
int variable_get_Real(ModelInstance *comp, fmi2ValueReference vr, fmi2Real *value);
int variable_set_Real(ModelInstance *comp, fmi2ValueReference vr, fmi2Real value);
int variable_get_Integer(ModelInstance *comp, fmi2ValueReference vr, fmi2Integer *value);
int variable_set_Integer(ModelInstance *comp, fmi2ValueReference vr, fmi2Integer value);
int variable_get_Boolean(ModelInstance *comp, fmi2ValueReference vr, fmi2Boolean *value);
int variable_set_Boolean(ModelInstance *comp, fmi2ValueReference vr, fmi2Boolean value);
int variable_get_String(ModelInstance *comp, fmi2ValueReference vr, fmi2String *value);
int variable_set_String(ModelInstance *comp, fmi2ValueReference vr, fmi2String value);

#endif
