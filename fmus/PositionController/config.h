/*
 * PositionController: model configuration for the shared FMI 2.0 glue.
 * The value references (VR_<name>) and the parameters (struct Params) come
 * from fmu_variables.h, generated from modelDescription.xml by the build.
 */
#ifndef PC_CONFIG_H
#define PC_CONFIG_H

#define MODEL_IDENTIFIER PositionController
#define HAS_MODEL_EXCHANGE 0   /* a sampled controller: Co-Simulation only */
#define NX 0

#include "fmu_variables.h"   /* generated: VR_<name>, START_/MIN_/MAX_<name>, Params */

typedef struct {
    Params p;
    double y_ref, y_C;          /* inputs */
    double y_ref_prev;          /* y_ref at the previous communication point */
    int have_prev;
    double h_last;              /* time between the last two samples (last step size) */
    double u, e, v_ref;         /* outputs */
} ModelData;

#endif
