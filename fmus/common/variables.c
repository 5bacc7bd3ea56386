/*
 * Get/set by value reference, shared by every native FMU.
 *
 * The parameters are not listed here nor in model.c: the build generates
 * their struct (Params) and the lists FMU_PARAMETERS_<Type>(X) of
 * X(name, tunable) from the modelDescription (fmu_variables.h), and the
 * macros below turn each list into the start values, a get and a set with
 * the range check [MIN_name, MAX_name] of the XML. Adding a parameter to the
 * XML is all it takes for it to be settable; model.c only reads d->p.name.
 *
 * Everything else (inputs, outputs, locals) comes from model.c's model_get_*
 * and model_set_*, asked first: they are what a master gets and sets every
 * step.
 */
#include "variables.h"
#include "fmu_variables.h"

/* fixed parameters only before the end of initialization, tunable ones at any
 * time a set is allowed (the mask of fmi2Set<Type> has been checked already) */
static int initializing(const ModelInstance *comp)
{
    return comp->s.state == MS_Instantiated || comp->s.state == MS_InitializationMode;
}

#define START_PARAMETER(name, tunable) p->name = START_##name;

void parameters_set_start(Params *p)
{
    (void)p;
    FMU_PARAMETERS_Real(START_PARAMETER)
    FMU_PARAMETERS_Integer(START_PARAMETER)
    FMU_PARAMETERS_Boolean(START_PARAMETER)
}

#define GET_PARAMETER(name, tunable) case VR_##name: *value = p->name; return VAR_OK;

#define SET_PARAMETER(name, tunable) case VR_##name:                        \
    if (!(tunable) && !may_set_fixed) return VAR_NOT_SETTABLE;              \
    if (!(value >= MIN_##name && value <= MAX_##name)) return VAR_OUT_OF_RANGE; \
    p->name = value;                                                        \
    return VAR_OK;

/* get/set of the parameters of FMI type T (C type CT), then of the model's
 * variables of that type (model_get_<t>, model_set_<t>) */
#define VARIABLE_ACCESS(T, t, CT)                                                      \
static int parameter_get_##T(const Params *p, fmi2ValueReference vr, CT *value)       \
{                                                                                      \
    (void)p; (void)value;                                                              \
    switch (vr) {                                                                      \
    FMU_PARAMETERS_##T(GET_PARAMETER)                                                  \
    default: return VAR_UNKNOWN;                                                       \
    }                                                                                  \
}                                                                                      \
static int parameter_set_##T(Params *p, fmi2ValueReference vr, CT value, int may_set_fixed) \
{                                                                                      \
    (void)p; (void)value; (void)may_set_fixed;                                         \
    switch (vr) {                                                                      \
    FMU_PARAMETERS_##T(SET_PARAMETER)                                                  \
    default: return VAR_UNKNOWN;                                                       \
    }                                                                                  \
}                                                                                      \
int variable_get_##T(ModelInstance *comp, fmi2ValueReference vr, CT *value)           \
{                                                                                      \
    int rc = model_get_##t(comp, vr, value);                                           \
    return rc == VAR_UNKNOWN ? parameter_get_##T(&comp->s.d.p, vr, value) : rc;        \
}                                                                                      \
int variable_set_##T(ModelInstance *comp, fmi2ValueReference vr, CT value)            \
{                                                                                      \
    CT current;                                                                        \
    int rc = model_set_##t(comp, vr, value);                                           \
    if (rc != VAR_UNKNOWN) return rc;                                                  \
    rc = parameter_set_##T(&comp->s.d.p, vr, value, initializing(comp));               \
    if (rc != VAR_UNKNOWN) return rc;                                                  \
    /* outputs, locals and states exist but are not settable (states only     */      \
    /* through fmi2SetContinuousStates)                                       */      \
    return model_get_##t(comp, vr, &current) == VAR_OK ? VAR_NOT_SETTABLE : VAR_UNKNOWN; \
}

VARIABLE_ACCESS(Real, real, fmi2Real)
VARIABLE_ACCESS(Integer, integer, fmi2Integer)
VARIABLE_ACCESS(Boolean, boolean, fmi2Boolean)

/* no String variables (the generator refuses them); stubs of the shape of a model's
 * model_get_integer / model_set_integer (../HydraulicServoAxis/model.c), deliberately: the FMI
 * glue's one function per call */
int variable_get_String(ModelInstance *comp, fmi2ValueReference vr, fmi2String *value)
{
    (void)comp; (void)vr; (void)value;
    return VAR_UNKNOWN;
}

int variable_set_String(ModelInstance *comp, fmi2ValueReference vr, fmi2String value)
{
    (void)comp; (void)vr; (void)value;
    return VAR_UNKNOWN;
}
