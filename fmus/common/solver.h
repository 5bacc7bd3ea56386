/*
 * Time in the native FMUs (solver.c): the Co-Simulation integrator and the
 * time events of Model Exchange. The FMI state machine and the argument
 * checks are fmi2Functions.c's; these functions are called in a valid state
 * with valid arguments.
 */
#ifndef SERVOAXIS_SOLVER_H
#define SERVOAXIS_SOLVER_H

#include "model.h"

/* Co-Simulation: advance the model from t to t + h (inputs held over the step) */
void solver_do_step(ModelInstance *comp, double t, double h);
/* Model Exchange: schedule the first time event at the end of initialization */
void solver_first_event(ModelInstance *comp);
/* Model Exchange: handle the time event at the current time, schedule the next */
void solver_event_update(ModelInstance *comp);

#endif
