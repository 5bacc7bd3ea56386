/*
 * HydraulicServoAxis: equations of the plant (pump with supply and return
 * lines, direct-acting proportional 4/3 valve, differential cylinder with
 * load, fluid temperature) and its sensors with noise and injectable faults.
 * The generic FMI glue is in ../common/ (see model.h); every default and its
 * source is listed in ../README.md.
 *
 * Pressures are gauge pressures [Pa] (tank = 0), positions [m], SI throughout.
 */
#include <math.h>
#include <string.h>

#include "model.h"
#include "fmu_variables.h"   /* VR_, START_/MIN_/MAX_ of every variable and Params, generated from the modelDescription */

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define T40 313.15            /* reference temperature of the viscosity-scaled terms [K] */
#define SMOOTH_EPS 2e-3       /* corner smoothing of the valve opening (fraction of travel) */
#define T_EPS 1e-9            /* tolerance of onset times [s] */
#define NEWTON_TOL 1e-2       /* pressure tolerance of the valve port nodes [Pa] */

/* state indices */
enum { X_pS = 0, X_alpha, X_pA, X_pB, X_y, X_v, X_yV, X_vV, X_T };

/* ------------------------------------------------------------------ */
/* random numbers: xoshiro256** seeded by splitmix64, Box-Muller normals */
/* ------------------------------------------------------------------ */

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static void rng_seed(Rng *r, uint64_t seed)
{
    uint64_t x = seed;
    int i;
    for (i = 0; i < 4; i++) r->s[i] = splitmix64(&x);
    r->has_spare = 0;
    r->spare = 0.0;
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

static uint64_t xoshiro(Rng *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0]; s[3] ^= s[1]; s[1] ^= s[2]; s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

static double uniform01(Rng *r) /* in (0, 1) */
{
    return ((double)(xoshiro(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

static double gauss(Rng *r)
{
    double u1, u2, rad;
    if (r->has_spare) { r->has_spare = 0; return r->spare; }
    u1 = uniform01(r);
    u2 = uniform01(r);
    rad = sqrt(-2.0 * log(u1));
    r->spare = rad * sin(2.0 * M_PI * u2);
    r->has_spare = 1;
    return rad * cos(2.0 * M_PI * u2);
}

/* ------------------------------------------------------------------ */
/* fluid properties                                                     */
/* ------------------------------------------------------------------ */

/* kinematic viscosity [m2/s], Walther: log10 log10(nu_cSt + 0.7) = A - B log10 T */
static double viscosity(const Params *p, double T)
{
    const double ln10 = 2.302585092994046;
    double w = p->walther_A - p->walther_B * log10(T);
    return (exp(ln10 * exp(ln10 * w)) - 0.7) * 1e-6;
}

/* bulk modulus of the air-free oil at 0 bar gauge [Pa] */
static double liquid_modulus(const Params *p, double T)
{
    return p->E_liq_40 * exp(-p->E_liq_tc * (T - T40));
}

/* effective bulk modulus [Pa] of oil with entrained air (isothermal gas) at
 * gauge pressure pg; E0 = liquid_modulus(T) */
static double bulk_modulus(const Params *p, double pg, double E0)
{
    double El = E0 + p->E_liq_dp * (pg > 0.0 ? pg : 0.0);
    double pabs = pg + p->p_atm;
    double r;
    if (pabs < 1e3) pabs = 1e3;
    r = p->air_fraction * p->p_atm / pabs;
    return El * (1.0 + r) / (1.0 + r * El / pabs);
}

/* ------------------------------------------------------------------ */
/* restrictions                                                         */
/* ------------------------------------------------------------------ */

/* valve edge: k * dp / (dp^2 + dp_lam^2)^(1/4) (turbulent, smooth laminar
 * transition) plus laminar clearance leakage G*dp; returns flow and slope */
static double edge_flow(double k, double G, double dplam2, double dp, double *dQ)
{
    double s = dp * dp + dplam2;
    double r = sqrt(sqrt(s));              /* s^(1/4) */
    *dQ = k * (0.5 * dp * dp + dplam2) / (s * r) + G;
    return k * dp / r + G * dp;
}

/* line: dp = Rl Q + Rt Q|Q| solved for Q; returns flow and slope dQ/ddp */
static double line_flow(double Rl, double Rt, double dp, double *dQ)
{
    double a = fabs(dp);
    double q = 2.0 * a / (Rl + sqrt(Rl * Rl + 4.0 * Rt * a));
    *dQ = 1.0 / (Rl + 2.0 * Rt * q);
    return dp >= 0.0 ? q : -q;
}

/* turbulent flow coefficient of an edge at spool position x in its opening
 * direction: progressive area law s (c + (1 - c) sqrt(s)) with overlap x_ov */
static double edge_coefficient(const Params *p, const Derived *dv, double x)
{
    double s = (x - p->x_overlap) / (p->y_V_max - p->x_overlap);
    double sp = 0.5 * (s + sqrt(s * s + SMOOTH_EPS * SMOOTH_EPS));
    if (sp > 1.0) sp = 1.0;
    return dv->k_V * sp * (p->c_lin + (1.0 - p->c_lin) * sqrt(sp));
}

/* ------------------------------------------------------------------ */
/* the equations                                                        */
/* ------------------------------------------------------------------ */

typedef struct {
    double pV, pT, pP, QS, QR, QPA, QAT, QPB, QBT, QA, QB, Qleak, EA, EB, ES, nu, GAB, Ffric;
    double Qpump, Qdisp, Qrelief, kPA, kAT, kPB, kBT, VA, VB, Fstop;
} Aux;

static int process_fault_on(const Params *p, double t, int which)
{
    return p->process_fault == which && t >= p->process_fault_time - T_EPS;
}

static void evaluate(ModelData *d, double t, const double x[], Aux *a, double dx[], int store_guess)
{
    const Params *p = &d->p;
    const Derived *dv = &d->dv;
    double pS = x[X_pS], pA = x[X_pA], pB = x[X_pB], y = x[X_y], v = x[X_v];
    double yV = x[X_yV], T = x[X_T];
    double nu_rel, Rl_sup, Rt_sup, Rl_ret, Rt_ret, GVl, dplam2, u;
    double lo, hi, pV, pT, f, df, dQ1, dQ2, dQ3;
    int i;

    a->nu = viscosity(p, T);
    nu_rel = a->nu / dv->nu_ref;

    /* supply path pump outlet -> (line) -> p_P sensor -> (fitting, congestion) -> valve P */
    Rl_sup = dv->Rl_S * nu_rel;
    Rt_sup = dv->Rt_S + dv->Rt_SC0;
    if (process_fault_on(p, t, 1)) {
        double open = 1.0 - p->process_fault_magnitude;
        if (open < 0.01) open = 0.01;
        Rt_sup = dv->Rt_S + dv->Rt_SC0 / (open * open);
    }
    /* return path valve T -> (fitting, congestion) -> (line) -> tank */
    Rl_ret = dv->Rl_R * nu_rel;
    Rt_ret = dv->Rt_R + dv->Rt_RC0;
    if (process_fault_on(p, t, 2)) {
        double open = 1.0 - p->process_fault_magnitude;
        if (open < 0.01) open = 0.01;
        Rt_ret = dv->Rt_R + dv->Rt_RC0 / (open * open);
    }

    /* valve edges */
    a->kPA = edge_coefficient(p, dv, yV);
    a->kBT = a->kPA;
    a->kAT = edge_coefficient(p, dv, -yV);
    a->kPB = p->k_VB * a->kAT;
    a->kBT *= p->k_VB;
    GVl = p->G_V_leak / nu_rel;
    dplam2 = p->dp_lam * p->dp_lam;

    /* algebraic node at valve port P: line flow = flow over P->A and P->B */
    lo = fmin(pS, fmin(pA, pB));
    hi = fmax(pS, fmax(pA, pB));
    pV = d->guess_pV;
    if (!(pV > lo && pV < hi)) pV = 0.5 * (lo + hi);
    for (i = 0; i < 80; i++) {
        double pn;
        a->QS = line_flow(Rl_sup, Rt_sup, pS - pV, &dQ1);
        a->QPA = edge_flow(a->kPA, GVl, dplam2, pV - pA, &dQ2);
        a->QPB = edge_flow(a->kPB, GVl, dplam2, pV - pB, &dQ3);
        f = a->QS - a->QPA - a->QPB;
        df = -(dQ1 + dQ2 + dQ3);
        if (f > 0.0) lo = pV; else hi = pV;
        pn = pV - f / df;
        if (!(pn > lo && pn < hi)) pn = 0.5 * (lo + hi);
        /* converged: keep pV and the flows evaluated there (the node balance
         * error is below |df| * NEWTON_TOL, i.e. < 1e-10 m3/s) */
        if (fabs(pn - pV) < NEWTON_TOL || hi - lo < NEWTON_TOL) break;
        pV = pn;
    }
    /* algebraic node at valve port T: A->T plus B->T = return line flow. The same safeguarded
     * Newton iteration as at port P above, deliberately written out a second time: each node has
     * its own flows and derivatives, and the plant's outputs are pinned by servoaxis regression */
    lo = fmin(0.0, fmin(pA, pB));
    hi = fmax(0.0, fmax(pA, pB));
    pT = d->guess_pT;
    if (!(pT > lo && pT < hi)) pT = 0.5 * (lo + hi);
    for (i = 0; i < 80; i++) {
        double pn;
        a->QAT = edge_flow(a->kAT, GVl, dplam2, pA - pT, &dQ1);
        a->QBT = edge_flow(a->kBT, GVl, dplam2, pB - pT, &dQ2);
        a->QR = line_flow(Rl_ret, Rt_ret, pT, &dQ3);
        f = a->QAT + a->QBT - a->QR;
        df = -(dQ1 + dQ2 + dQ3);
        if (f > 0.0) lo = pT; else hi = pT;
        pn = pT - f / df;
        if (!(pn > lo && pn < hi)) pn = 0.5 * (lo + hi);
        if (fabs(pn - pT) < NEWTON_TOL || hi - lo < NEWTON_TOL) break;
        pT = pn;
    }
    if (store_guess) { d->guess_pV = pV; d->guess_pT = pT; }
    a->pV = pV;
    a->pT = pT;
    /* p_P sensor sits between the supply line and the fitting */
    a->pP = pS - (dv->Rl_S * nu_rel * a->QS + dv->Rt_S * a->QS * fabs(a->QS));
    a->QA = a->QPA - a->QAT;
    a->QB = a->QPB - a->QBT;

    /* cylinder */
    a->GAB = p->G_AB_nom;
    if (process_fault_on(p, t, 3)) a->GAB += p->process_fault_magnitude * p->G_AB_fault;
    a->GAB /= nu_rel;
    a->Qleak = a->GAB * (pA - pB);
    {
        double E0 = liquid_modulus(p, T);
        a->EA = bulk_modulus(p, pA, E0);
        a->EB = bulk_modulus(p, pB, E0);
        a->ES = bulk_modulus(p, pS, E0);
    }
    a->VA = p->V_0A + dv->A_A * y;
    if (a->VA < 0.1 * p->V_0A) a->VA = 0.1 * p->V_0A;
    a->VB = p->V_0B + dv->A_B * (p->stroke - y);
    if (a->VB < 0.1 * p->V_0B) a->VB = 0.1 * p->V_0B;

    /* friction: Stribeck + viscous, smoothed through zero velocity */
    a->Ffric = (p->F_C + (p->F_S - p->F_C) * exp(-(v / p->v_Stribeck) * (v / p->v_Stribeck)))
               * tanh(v / p->v_smooth) + p->b_visc * v;
    /* end stops: stiff spring with a damper that fades in over 10 um */
    a->Fstop = 0.0;
    if (y < 0.0) {
        double pen = -y, ramp = pen < 1e-5 ? pen / 1e-5 : 1.0;
        double F = p->k_stop * pen - p->d_stop * ramp * v;
        a->Fstop = F > 0.0 ? F : 0.0;
    } else if (y > p->stroke) {
        double pen = y - p->stroke, ramp = pen < 1e-5 ? pen / 1e-5 : 1.0;
        double F = p->k_stop * pen + p->d_stop * ramp * v;
        a->Fstop = F > 0.0 ? -F : 0.0;
    }

    /* pump: first-order displacement regulation, flow ripple */
    {
        double ac = (p->p_S_set - pS) / p->dp_reg;
        if (ac < 0.0) ac = 0.0;
        if (ac > 1.0) ac = 1.0;
        a->Qdisp = x[X_alpha] * dv->Q_disp_max * (1.0 + p->ripple * sin(dv->w_ripple * t));
        a->Qpump = a->Qdisp - p->G_pump_leak / nu_rel * pS;
        /* pressure relief valve at the pump outlet (to tank) */
        a->Qrelief = pS > p->p_relief ? p->G_relief * (pS - p->p_relief) : 0.0;
        if (dx) dx[X_alpha] = (ac - x[X_alpha]) / p->tau_pump;
    }

    if (!dx) return;
    u = d->u;
    if (u > 1.0) u = 1.0;
    if (u < -1.0) u = -1.0;
    dx[X_pS] = a->ES / p->V_S * (a->Qpump - a->Qrelief - a->QS);
    dx[X_pA] = a->EA / a->VA * (a->QA - dv->A_A * v - a->Qleak);
    dx[X_pB] = a->EB / a->VB * (a->QB + dv->A_B * v + a->Qleak);
    dx[X_y] = v;
    dx[X_v] = (pA * dv->A_A - pB * dv->A_B - a->Ffric - d->F_load + a->Fstop) / p->m_load;
    dx[X_yV] = x[X_vV];
    dx[X_vV] = dv->w_V * dv->w_V * (u * p->y_V_max - yV) - 2.0 * p->zeta_V * dv->w_V * x[X_vV];
    dx[X_T] = (pS * a->Qdisp - p->G_th * (T - p->T_cool)) / p->C_th;
}

/* ------------------------------------------------------------------ */
/* model interface                                                      */
/* ------------------------------------------------------------------ */

void model_set_start_values(ModelData *d)
{
    d->u = START_u;
    d->F_load = START_F_load;
}

static void compute_derived(ModelData *d)
{
    const Params *p = &d->p;
    Derived *dv = &d->dv;
    double Q2 = p->Q_line_ref * p->Q_line_ref;
    dv->A_A = M_PI / 4.0 * p->d_piston * p->d_piston;
    dv->A_B = M_PI / 4.0 * (p->d_piston * p->d_piston - p->d_rod * p->d_rod);
    dv->k_V = p->Q_V_nom / sqrt(p->dp_V_nom);
    dv->Q_disp_max = p->V_g * p->n_pump;
    dv->w_ripple = 2.0 * M_PI * p->n_pump * p->z_pistons * ((p->z_pistons % 2) ? 2.0 : 1.0);
    dv->w_V = 2.0 * M_PI * p->f_V;
    dv->nu_ref = viscosity(p, T40);
    dv->Rl_S = p->dp_supply_lam / p->Q_line_ref;
    dv->Rt_S = p->dp_supply_turb / Q2;
    dv->Rt_SC0 = p->dp_supply_fitting / Q2;
    dv->Rl_R = p->dp_return_lam / p->Q_line_ref;
    dv->Rt_R = p->dp_return_turb / Q2;
    dv->Rt_RC0 = p->dp_return_fitting / Q2;
}

void model_update_outputs(ModelData *d, double t)
{
    Aux a;
    evaluate(d, t, d->x, &a, d->der, 0);
    d->p_P_true = a.pP;
    d->Q_A = a.QA;
    d->Q_B = a.QB;
    d->Q_leak = a.Qleak;
    d->b_VA = d->x[X_yV] >= 0.0 ? a.kPA : -a.kAT;
    d->b_VB = d->x[X_yV] < 0.0 ? a.kPB : -a.kBT;
    d->E_A = a.EA;
    d->E_B = a.EB;
    d->p_V = a.pV;
    d->p_T = a.pT;
    d->Q_pump = a.Qpump;
    d->F_fric = a.Ffric;
    d->G_AB = a.GAB;
    d->nu = a.nu;
}

static double sensor_true(const ModelData *d, int i)
{
    switch (i) {
    case 0: return d->x[X_pS];
    case 1: return d->p_P_true;
    case 2: return d->x[X_pA];
    case 3: return d->x[X_pB];
    case 4: return d->x[X_T];
    case 5: return d->x[X_yV];
    default: return d->x[X_y];
    }
}

static double sensor_sigma(const ModelData *d, int i)
{
    const Params *p = &d->p;
    if (i <= 3) return p->sigma_p_rel * p->p_sensor_range;
    if (i == 4) return p->sigma_T;
    if (i == 5) return p->sigma_y_V;
    return p->sigma_y;
}

static int sensor_fault_on(const Params *p, double t)
{
    return p->fault_sensor >= 1 && p->fault_sensor <= N_SENSORS && t >= p->fault_time - T_EPS;
}

void model_sample(ModelData *d, double t)
{
    const Params *p = &d->p;
    double n[N_SENSORS], nf;
    int i;
    /* fixed number of draws per sample: the noise of one sensor never depends
     * on faults of another; the fault noise has its own stream */
    for (i = 0; i < N_SENSORS; i++) n[i] = gauss(&d->rng_noise);
    nf = gauss(&d->rng_fault);
    for (i = 0; i < N_SENSORS; i++) {
        double m = sensor_true(d, i) + sensor_sigma(d, i) * n[i];
        if (i == p->fault_sensor - 1 && sensor_fault_on(p, t)) {
            switch (p->fault_kind) {
            case 1: m += p->fault_magnitude; break;
            case 2: m *= p->fault_magnitude; break;
            case 3: m += p->fault_magnitude * (t - p->fault_time); break;
            case 4:
                if (!d->stuck_active) {
                    d->stuck_active = 1;
                    d->stuck_value = d->have_last ? d->last_meas[i] : m;
                }
                m = d->stuck_value;
                break;
            case 5: m = NAN; break;
            case 6: m += p->fault_magnitude * nf; break;
            default: break;
            }
        }
        d->meas[i] = m;
        d->last_meas[i] = m;
    }
    d->have_last = 1;
}

int model_initialize(ModelInstance *comp, double t)
{
    ModelData *d = &comp->s.d;
    const Params *p = &d->p;
    double alpha0, u;
    uint64_t seed;
    if (p->d_rod >= p->d_piston) {
        logError(comp, "d_rod (%g) must be smaller than d_piston (%g)", p->d_rod, p->d_piston);
        return 1;
    }
    if (p->x_overlap >= p->y_V_max) {
        logError(comp, "x_overlap must be smaller than y_V_max");
        return 1;
    }
    compute_derived(d);
    alpha0 = p->G_pump_leak * p->p_S_set / d->dv.Q_disp_max;
    if (alpha0 > 1.0) alpha0 = 1.0;
    d->x[X_alpha] = alpha0;
    d->x[X_pS] = p->p_S_set - alpha0 * p->dp_reg;
    d->x[X_pB] = 0.5 * d->x[X_pS];
    d->x[X_pA] = (d->x[X_pB] * d->dv.A_B + d->F_load) / d->dv.A_A;
    if (d->x[X_pA] < 0.0) d->x[X_pA] = 0.0;
    d->x[X_y] = p->y_start;
    d->x[X_v] = 0.0;
    u = d->u > 1.0 ? 1.0 : (d->u < -1.0 ? -1.0 : d->u);
    d->x[X_yV] = u * p->y_V_max;
    d->x[X_vV] = 0.0;
    d->x[X_T] = p->T_P_start;
    d->guess_pV = d->x[X_pS];
    d->guess_pT = 0.0;
    seed = (uint64_t)(uint32_t)p->noise_seed;
    rng_seed(&d->rng_noise, seed * 2u + 1u);
    rng_seed(&d->rng_fault, seed * 2u + 0x5DEECE66Dull);
    d->have_last = 0;
    d->stuck_active = 0;
    d->t_sample0 = t;
    d->k_sample = 0;
    model_update_outputs(d, t);
    model_sample(d, t);
    return 0;
}

void model_get_states(const ModelData *d, double x[])
{
    memcpy(x, d->x, sizeof d->x);
}

void model_set_states(ModelData *d, const double x[])
{
    memcpy(d->x, x, sizeof d->x);
}

void model_get_nominals(const ModelData *d, double nominal[])
{
    (void)d;
    nominal[X_pS] = 1e6;
    nominal[X_alpha] = 1.0;
    nominal[X_pA] = 1e6;
    nominal[X_pB] = 1e6;
    nominal[X_y] = 0.1;
    nominal[X_v] = 0.1;
    nominal[X_yV] = 1e-3;
    nominal[X_vV] = 0.1;
    nominal[X_T] = 300.0;
}

void model_derivatives(ModelData *d, double t, const double x[], double dx[])
{
    Aux a;
    evaluate(d, t, x, &a, dx, 1);
}

void model_begin_step(ModelData *d, double t, double h)
{
    (void)d; (void)t; (void)h;
}

/* number of RK4 sub-steps: at least n_substeps_min, more when the fastest
 * eigenvalue (bounded from the largest conductance of the open valve edges,
 * the stop and friction stiffness) would leave RK4's stability region */
int model_substeps(ModelData *d, double t, double h)
{
    const Params *p = &d->p;
    const Derived *dv = &d->dv;
    Aux a;
    double g0, lamA, lamB, lam, nu_rel;
    int n;
    evaluate(d, t, d->x, &a, NULL, 0);
    nu_rel = a.nu / dv->nu_ref;
    g0 = 1.0 / sqrt(p->dp_lam);
    lamA = a.EA / a.VA * ((a.kPA + a.kAT) * g0 + 2.0 * p->G_V_leak / nu_rel + a.GAB);
    lamB = a.EB / a.VB * ((a.kPB + a.kBT) * g0 + 2.0 * p->G_V_leak / nu_rel + a.GAB);
    lam = fmax(lamA, lamB);
    lam = fmax(lam, a.ES / p->V_S * p->G_relief);
    lam = fmax(lam, (p->F_S / p->v_smooth + p->b_visc) / p->m_load);
    lam = fmax(lam, sqrt(p->k_stop / p->m_load));
    if (d->x[X_y] < 1e-3 || d->x[X_y] > p->stroke - 1e-3) lam = fmax(lam, p->d_stop / p->m_load);
    lam = fmax(lam, sqrt((a.EA * dv->A_A * dv->A_A / a.VA + a.EB * dv->A_B * dv->A_B / a.VB) / p->m_load));
    n = (int)ceil(h * lam / 1.2);
    if (n < p->n_substeps_min) n = p->n_substeps_min;
    if (n > 1000) n = 1000;
    return n;
}

double model_first_event(ModelData *d, double t)
{
    double te = d->t_sample0 + d->p.T_sample;
    if (d->p.process_fault != 0 && d->p.process_fault_time > t + T_EPS && d->p.process_fault_time < te)
        te = d->p.process_fault_time;
    d->k_sample = 0;
    return te;
}

double model_event_update(ModelData *d, double t)
{
    double next = d->t_sample0 + (double)(d->k_sample + 1) * d->p.T_sample;
    if (t >= next - T_EPS) {
        d->k_sample++;
        model_update_outputs(d, t);
        model_sample(d, t);
        next = d->t_sample0 + (double)(d->k_sample + 1) * d->p.T_sample;
    }
    if (d->p.process_fault != 0 && d->p.process_fault_time > t + T_EPS && d->p.process_fault_time < next)
        next = d->p.process_fault_time;
    return next;
}

/* ------------------------------------------------------------------ */
/* get / set                                                            */
/* ------------------------------------------------------------------ */

int model_get_real(ModelInstance *comp, fmi2ValueReference vr, double *value)
{
    ModelData *d = &comp->s.d;
    switch (vr) {
    case VR_u: *value = d->u; return VAR_OK;
    case VR_F_load: *value = d->F_load; return VAR_OK;
    case VR_p_S: *value = d->meas[0]; return VAR_OK;
    case VR_p_P: *value = d->meas[1]; return VAR_OK;
    case VR_p_A: *value = d->meas[2]; return VAR_OK;
    case VR_p_B: *value = d->meas[3]; return VAR_OK;
    case VR_T_P: *value = d->meas[4]; return VAR_OK;
    case VR_y_V: *value = d->meas[5]; return VAR_OK;
    case VR_y: *value = d->meas[6]; return VAR_OK;
    case VR_y_true: *value = d->x[X_y]; return VAR_OK;
    case VR_v_true: *value = d->x[X_v]; return VAR_OK;
    case VR_p_A_true: *value = d->x[X_pA]; return VAR_OK;
    case VR_p_B_true: *value = d->x[X_pB]; return VAR_OK;
    case VR_p_S_true: *value = d->x[X_pS]; return VAR_OK;
    case VR_p_P_true: *value = d->p_P_true; return VAR_OK;
    case VR_y_V_true: *value = d->x[X_yV]; return VAR_OK;
    case VR_T_P_true: *value = d->x[X_T]; return VAR_OK;
    case VR_Q_A_true: *value = d->Q_A; return VAR_OK;
    case VR_Q_B_true: *value = d->Q_B; return VAR_OK;
    case VR_Q_leak_true: *value = d->Q_leak; return VAR_OK;
    case VR_b_VA_true: *value = d->b_VA; return VAR_OK;
    case VR_b_VB_true: *value = d->b_VB; return VAR_OK;
    case VR_E_A_true: *value = d->E_A; return VAR_OK;
    case VR_E_B_true: *value = d->E_B; return VAR_OK;
    case VR_p_V_true: *value = d->p_V; return VAR_OK;
    case VR_p_T_true: *value = d->p_T; return VAR_OK;
    case VR_Q_pump_true: *value = d->Q_pump; return VAR_OK;
    case VR_F_friction_true: *value = d->F_fric; return VAR_OK;
    case VR_G_AB_true: *value = d->G_AB; return VAR_OK;
    case VR_nu_true: *value = d->nu; return VAR_OK;
    case VR_alpha_pump: *value = d->x[X_alpha]; return VAR_OK;
    case VR_v_V: *value = d->x[X_vV]; return VAR_OK;
    case VR_der_p_S_true: *value = d->der[X_pS]; return VAR_OK;
    case VR_der_alpha_pump: *value = d->der[X_alpha]; return VAR_OK;
    case VR_der_p_A_true: *value = d->der[X_pA]; return VAR_OK;
    case VR_der_p_B_true: *value = d->der[X_pB]; return VAR_OK;
    case VR_der_y_true: *value = d->der[X_y]; return VAR_OK;
    case VR_der_v_true: *value = d->der[X_v]; return VAR_OK;
    case VR_der_y_V_true: *value = d->der[X_yV]; return VAR_OK;
    case VR_der_v_V: *value = d->der[X_vV]; return VAR_OK;
    case VR_der_T_P_true: *value = d->der[X_T]; return VAR_OK;
    default: return VAR_UNKNOWN;
    }
}

/* the inputs; parameters are set by ../common/variables.c. Every model.c writes its own
 * model_get_* / model_set_* switches (../PositionController/model.c has the same shape),
 * deliberately: the contract of ../common/model.h, one switch per model and type */
int model_set_real(ModelInstance *comp, fmi2ValueReference vr, double value)
{
    ModelData *d = &comp->s.d;
    switch (vr) {
    case VR_u: d->u = value; return VAR_OK;
    case VR_F_load: d->F_load = value; return VAR_OK;
    default: return VAR_UNKNOWN;
    }
}

/* the Integer variables are all parameters (../common/variables.c). These stubs have the
 * shape of variables.c's String stubs, deliberately: one function per call of the model.h
 * contract, even where a type has no variable of the model's own */
int model_get_integer(ModelInstance *comp, fmi2ValueReference vr, int *value)
{
    (void)comp; (void)vr; (void)value;
    return VAR_UNKNOWN;
}

int model_set_integer(ModelInstance *comp, fmi2ValueReference vr, int value)
{
    (void)comp; (void)vr; (void)value;
    return VAR_UNKNOWN;
}

int model_get_boolean(ModelInstance *comp, fmi2ValueReference vr, int *value)
{
    ModelData *d = &comp->s.d;
    double t = comp->s.time;
    switch (vr) {
    case VR_process_fault_active:
        *value = d->p.process_fault != 0 && t >= d->p.process_fault_time - T_EPS;
        return VAR_OK;
    case VR_sensor_fault_active:
        *value = sensor_fault_on(&d->p, t);
        return VAR_OK;
    default: return VAR_UNKNOWN;
    }
}

/* both Boolean variables are outputs */
int model_set_boolean(ModelInstance *comp, fmi2ValueReference vr, int value)
{
    (void)comp; (void)vr; (void)value;
    return VAR_UNKNOWN;
}
