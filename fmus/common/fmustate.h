/*
 * The FMU state of the native FMUs (fmustate.c): fmi2Get/Set/FreeFMUstate and
 * the (de)serialization, called by fmi2Functions.c after its state and
 * argument checks. Each logs its own failures and returns the fmi2Status.
 */
#ifndef SERVOAXIS_FMUSTATE_H
#define SERVOAXIS_FMUSTATE_H

#include "model.h"

fmi2Status fmustate_get(ModelInstance *comp, fmi2FMUstate *state);
fmi2Status fmustate_set(ModelInstance *comp, fmi2FMUstate state);
void fmustate_free(fmi2FMUstate *state);
size_t fmustate_serialized_size(void);
fmi2Status fmustate_serialize(ModelInstance *comp, fmi2FMUstate state, fmi2Byte out[], size_t size);
fmi2Status fmustate_deserialize(ModelInstance *comp, const fmi2Byte in[], size_t size, fmi2FMUstate *state);

#endif
