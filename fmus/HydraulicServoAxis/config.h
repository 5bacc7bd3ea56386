/*
 * HydraulicServoAxis: model configuration for the shared FMI 2.0 glue.
 * Value references must match modelDescription/HydraulicServoAxis.xml
 * (tests/test_plant.py checks every start value through the FMU).
 */
#ifndef HSA_CONFIG_H
#define HSA_CONFIG_H

#include <stdint.h>

#define MODEL_IDENTIFIER HydraulicServoAxis
#define HAS_MODEL_EXCHANGE 1
#define NX 9    /* p_S, alpha_pump, p_A, p_B, y, v, y_V, v_V, T_P */
#define N_SENSORS 7

/* ---- value references ---------------------------------------------- */
enum {
    /* inputs */
    VR_u = 1, VR_F_load = 2,
    /* measured outputs (sampled) */
    VR_p_S = 10, VR_p_P = 11, VR_p_A = 12, VR_p_B = 13, VR_T_P = 14, VR_y_V = 15, VR_y = 16,
    /* true outputs */
    VR_y_true = 20, VR_v_true = 21, VR_p_A_true = 22, VR_p_B_true = 23, VR_p_S_true = 24,
    VR_p_P_true = 25, VR_y_V_true = 26, VR_T_P_true = 27, VR_Q_A_true = 28, VR_Q_B_true = 29,
    VR_Q_leak_true = 30, VR_b_VA_true = 31, VR_b_VB_true = 32, VR_E_A_true = 33, VR_E_B_true = 34,
    VR_p_V_true = 35, VR_p_T_true = 36, VR_Q_pump_true = 37, VR_F_friction_true = 38,
    VR_G_AB_true = 39, VR_nu_true = 40, VR_process_fault_active = 41, VR_sensor_fault_active = 42,
    /* local states */
    VR_alpha_pump = 50, VR_v_V = 51,
    /* derivatives */
    VR_der_p_S = 60, VR_der_alpha = 61, VR_der_p_A = 62, VR_der_p_B = 63, VR_der_y = 64,
    VR_der_v = 65, VR_der_y_V = 66, VR_der_v_V = 67, VR_der_T_P = 68,
    /* parameters: fault injection (INTERFACE.md) */
    VR_fault_sensor = 100, VR_fault_kind = 101, VR_fault_magnitude = 102, VR_fault_time = 103,
    VR_process_fault = 104, VR_process_fault_magnitude = 105, VR_process_fault_time = 106,
    VR_noise_seed = 107, VR_T_P_start = 108, VR_stroke = 109, VR_p_sensor_range = 110,
    VR_y_start = 111,
    /* parameters: pump and lines */
    VR_p_S_set = 120, VR_dp_reg = 121, VR_tau_pump = 122, VR_V_g = 123, VR_n_pump = 124,
    VR_z_pistons = 125, VR_ripple = 126, VR_G_pump_leak = 127, VR_V_S = 128, VR_Q_line_ref = 129,
    VR_dp_supply_lam = 130, VR_dp_supply_turb = 131, VR_dp_supply_fitting = 132,
    VR_dp_return_lam = 133, VR_dp_return_turb = 134, VR_dp_return_fitting = 135,
    VR_p_relief = 136, VR_G_relief = 137,
    /* parameters: valve */
    VR_Q_V_nom = 140, VR_dp_V_nom = 141, VR_y_V_max = 142, VR_f_V = 143, VR_zeta_V = 144,
    VR_x_overlap = 145, VR_c_lin = 146, VR_dp_lam = 147, VR_G_V_leak = 148, VR_k_VB = 149,
    /* parameters: cylinder and load */
    VR_d_piston = 160, VR_d_rod = 161, VR_V_0A = 162, VR_V_0B = 163, VR_G_AB_nom = 164,
    VR_G_AB_fault = 165, VR_m_load = 166, VR_F_C = 167, VR_F_S = 168, VR_v_Stribeck = 169,
    VR_b_visc = 170, VR_v_smooth = 171, VR_k_stop = 172, VR_d_stop = 173,
    /* parameters: fluid and thermal */
    VR_air_fraction = 181, VR_p_atm = 182, VR_E_liq_40 = 183, VR_E_liq_tc = 184,
    VR_E_liq_dp = 185, VR_walther_A = 186, VR_walther_B = 187, VR_C_th = 188, VR_G_th = 189,
    VR_T_cool = 190,
    /* parameters: sensors and solver */
    VR_sigma_p_rel = 200, VR_sigma_y = 201, VR_sigma_y_V = 202, VR_sigma_T = 203,
    VR_T_sample = 204, VR_n_substeps_min = 205
};

/* ---- the model's data (plain old data: the FMU state is a copy) ------ */
typedef struct {
    uint64_t s[4];
    int has_spare;
    double spare;
} Rng;

typedef struct {
    /* fault injection */
    int fault_sensor, fault_kind, process_fault, noise_seed;
    double fault_magnitude, fault_time, process_fault_magnitude, process_fault_time;
    double T_P_start, stroke, p_sensor_range, y_start;
    /* pump and lines */
    double p_S_set, dp_reg, tau_pump, V_g, n_pump, ripple, G_pump_leak, V_S, Q_line_ref;
    int z_pistons;
    double dp_supply_lam, dp_supply_turb, dp_supply_fitting;
    double dp_return_lam, dp_return_turb, dp_return_fitting, p_relief, G_relief;
    /* valve */
    double Q_V_nom, dp_V_nom, y_V_max, f_V, zeta_V, x_overlap, c_lin, dp_lam, G_V_leak, k_VB;
    /* cylinder and load */
    double d_piston, d_rod, V_0A, V_0B, G_AB_nom, G_AB_fault, m_load, F_C, F_S, v_Stribeck;
    double b_visc, v_smooth, k_stop, d_stop;
    /* fluid and thermal */
    double air_fraction, p_atm, E_liq_40, E_liq_tc, E_liq_dp, walther_A, walther_B;
    double C_th, G_th, T_cool;
    /* sensors and solver */
    double sigma_p_rel, sigma_y, sigma_y_V, sigma_T, T_sample;
    int n_substeps_min;
} Params;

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
