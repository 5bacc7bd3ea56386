/*
 * PositionController: sampled position controller of the servo axis.
 *
 * At every fmi2DoStep(t, h) the controller samples its inputs (the values set
 * before the call, i.e. at t) and computes
 *
 *   e     = y_ref - y_C
 *   v_ref = (y_ref(t) - y_ref(t - h_prev)) / h_prev   (backward difference of the samples)
 *   u     = sat( K_p e + K_ff v_ref + u_overlap tanh(e / e_overlap) ),  |u| <= 1
 *
 * with K_ff = K_ff_ext for v_ref >= 0 and K_ff_ret otherwise (the
 * differential cylinder's velocity gain differs per direction).  u is held
 * (zero-order hold) until the next sample, so a master that sets y_ref, y_C at
 * t_k, calls fmi2DoStep(t_k, T_0) and reads u applies the command computed
 * from the samples at t_k over [t_k, t_k+1) - the loop of servoaxis/sim/master.py.
 * At the end of initialization u is computed from the initial inputs; the
 * first sample has v_ref = 0.  Gains are designed in servoaxis/design/controller_design.py and written
 * into the modelDescription's start values.
 */
#include <math.h>

#include "model.h"
#include "fmu_variables.h"   /* VR_, START_/MIN_/MAX_ of every variable and Params, generated from the modelDescription */

/* control law on the current inputs; T = time since the previous sample */
static void compute(ModelData *d, double T)
{
    const Params *p = &d->p;
    double k_ff, u;
    d->e = d->y_ref - d->y_C;
    d->v_ref = (d->have_prev && T > 0.0) ? (d->y_ref - d->y_ref_prev) / T : 0.0;
    k_ff = d->v_ref >= 0.0 ? p->K_ff_ext : p->K_ff_ret;
    u = p->K_p * d->e + k_ff * d->v_ref;
    if (p->u_overlap != 0.0 && p->e_overlap > 0.0) u += p->u_overlap * tanh(d->e / p->e_overlap);
    if (u > 1.0) u = 1.0;
    if (u < -1.0) u = -1.0;
    if (u != u) u = 0.0;        /* NaN input: command the valve to null */
    d->u = u;
}

void model_set_start_values(ModelData *d)
{
    d->y_ref = START_y_ref;
    d->y_C = START_y_C;
}

int model_initialize(ModelInstance *comp, double t)
{
    ModelData *d = &comp->s.d;
    (void)t;
    d->have_prev = 0;      /* the first sample (first fmi2DoStep) has v_ref = 0 */
    d->h_last = 0.0;
    compute(d, 0.0);
    return 0;
}

/* outputs are held between samples: nothing to recompute on a set of the inputs */
void model_update_outputs(ModelData *d, double t) { (void)d; (void)t; }

/* sample the inputs at the start of the step and compute the held command */
void model_begin_step(ModelData *d, double t, double h)
{
    (void)t;
    compute(d, d->h_last);
    d->y_ref_prev = d->y_ref;
    d->have_prev = 1;
    d->h_last = h;
}

int model_substeps(ModelData *d, double t, double h) { (void)d; (void)t; (void)h; return 1; }
void model_sample(ModelData *d, double t) { (void)d; (void)t; }
double model_first_event(ModelData *d, double t) { (void)d; (void)t; return -1.0; }
double model_event_update(ModelData *d, double t) { (void)d; (void)t; return -1.0; }
void model_get_states(const ModelData *d, double x[]) { (void)d; (void)x; }
void model_set_states(ModelData *d, const double x[]) { (void)d; (void)x; }
void model_get_nominals(const ModelData *d, double x[]) { (void)d; (void)x; }
void model_derivatives(ModelData *d, double t, const double x[], double dx[])
{
    (void)d; (void)t; (void)x; (void)dx;
}

/* the gains are parameters, got and set by ../common/variables.c (tunable: they may
 * be changed during the simulation, within the modelDescription's min/max) */
int model_get_real(ModelInstance *comp, fmi2ValueReference vr, double *value)
{
    ModelData *d = &comp->s.d;
    switch (vr) {
    case VR_y_ref: *value = d->y_ref; return VAR_OK;
    case VR_y_C: *value = d->y_C; return VAR_OK;
    case VR_u: *value = d->u; return VAR_OK;
    case VR_e: *value = d->e; return VAR_OK;
    case VR_v_ref: *value = d->v_ref; return VAR_OK;
    default: return VAR_UNKNOWN;
    }
}

/* the inputs: the same switch shape as ../HydraulicServoAxis/model.c's model_set_real,
 * deliberately (each model.c implements the contract of ../common/model.h) */
int model_set_real(ModelInstance *comp, fmi2ValueReference vr, double value)
{
    ModelData *d = &comp->s.d;
    switch (vr) {
    case VR_y_ref: d->y_ref = value; return VAR_OK;
    case VR_y_C: d->y_C = value; return VAR_OK;
    default: return VAR_UNKNOWN;
    }
}

int model_get_integer(ModelInstance *c, fmi2ValueReference vr, int *v) { (void)c; (void)vr; (void)v; return VAR_UNKNOWN; }
int model_set_integer(ModelInstance *c, fmi2ValueReference vr, int v) { (void)c; (void)vr; (void)v; return VAR_UNKNOWN; }
int model_get_boolean(ModelInstance *c, fmi2ValueReference vr, int *v) { (void)c; (void)vr; (void)v; return VAR_UNKNOWN; }
int model_set_boolean(ModelInstance *c, fmi2ValueReference vr, int v) { (void)c; (void)vr; (void)v; return VAR_UNKNOWN; }
