/*
 * HydraulicServoAxis: model configuration for the shared FMI 2.0 glue.
 * The value references (VR_<name>), the parameters (struct Params, one field
 * per parameter of the modelDescription) and their start/min/max come from
 * fmu_variables.h, generated from modelDescription.xml by the build.
 */
#ifndef HSA_CONFIG_H
#define HSA_CONFIG_H

#include <stdint.h>

#include "fmu_variables.h"   /* generated: VR_<name>, START_/MIN_/MAX_<name>, Params */

#define MODEL_IDENTIFIER HydraulicServoAxis
#define HAS_MODEL_EXCHANGE 1
#define NX 9    /* p_S, alpha_pump, p_A, p_B, y, v, y_V, v_V, T_P */
#define N_SENSORS 7

/* ---- the model's data (plain old data: the FMU state is a copy) ------ */
typedef struct {
    uint64_t s[4];
    int has_spare;
    double spare;
} Rng;

typedef struct {
    double A_A, A_B, k_V, Q_disp_max, w_ripple, w_V, nu_ref;
    double Rl_S, Rt_S, Rt_SC0, Rl_R, Rt_R, Rt_RC0;   /* line resistances at 40 degC */
} Derived;

typedef struct {
    Params p;
    Derived dv;
    /* inputs */
    double u, F_load;
    /* continuous states */
    double x[NX];
    /* continuous outputs (computed by model_update_outputs) */
    double p_P_true, Q_A, Q_B, Q_leak, b_VA, b_VB, E_A, E_B, p_V, p_T, Q_pump, F_fric, G_AB, nu;
    double der[NX];
    /* sensors */
    double meas[N_SENSORS];
    double last_meas[N_SENSORS];
    int have_last;
    int stuck_active;
    double stuck_value;
    Rng rng_noise, rng_fault;
    /* Model Exchange sampling */
    double t_sample0;
    long long k_sample;
    /* warm starts of the two algebraic loops (valve ports P and T) */
    double guess_pV, guess_pT;
} ModelData;

#endif
