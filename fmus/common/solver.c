/*
 * Time in the native FMUs: Co-Simulation integrates the model's equations
 * with classic RK4 on equal sub-steps (the model chooses their number per
 * communication step from a bound of its fastest eigenvalue, see
 * model_substeps), then samples the discrete outputs at the communication
 * point; Model Exchange leaves the integration to the importer and only has
 * time events (the sensor samples, a fault onset), which the model schedules.
 */
#include "solver.h"

#if NX > 0
/* n classic RK4 steps of h / n each from the states in d; inputs held */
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

void solver_do_step(ModelInstance *comp, double t, double h)
{
    model_begin_step(&comp->s.d, t, h);
#if NX > 0   /* a model without states (the controller) has nothing to integrate */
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
}

static void schedule(ModelInstance *comp, double te)
{
    comp->s.nextEventTimeDefined = te >= 0.0;
    comp->s.nextEventTime = te >= 0.0 ? te : 0.0;
}

void solver_first_event(ModelInstance *comp)
{
    schedule(comp, model_first_event(&comp->s.d, comp->s.time));
}

void solver_event_update(ModelInstance *comp)
{
    schedule(comp, model_event_update(&comp->s.d, comp->s.time));
    comp->s.isDirtyValues = 1;
}
