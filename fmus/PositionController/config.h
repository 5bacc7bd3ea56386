/*
 * PositionController: model configuration for the shared FMI 2.0 glue.
 * Value references must match modelDescription/PositionController.xml.
 */
#ifndef PC_CONFIG_H
#define PC_CONFIG_H

#define MODEL_IDENTIFIER PositionController
#define HAS_MODEL_EXCHANGE 0   /* a sampled controller: Co-Simulation only */
#define NX 0

enum {
    VR_y_ref = 1, VR_y_C = 2, VR_u = 3,
    VR_e = 4, VR_v_ref = 5,
    VR_K_p = 10, VR_K_ff_ext = 11, VR_K_ff_ret = 12, VR_u_overlap = 13, VR_e_overlap = 14
};

typedef struct {
    double K_p, K_ff_ext, K_ff_ret, u_overlap, e_overlap;
} Params;

typedef struct {
    Params p;
    double y_ref, y_C;          /* inputs */
    double y_ref_prev;          /* y_ref at the previous communication point */
    int have_prev;
    double h_last;              /* time between the last two samples (last step size) */
    double u, e, v_ref;         /* outputs */
} ModelData;

#endif
