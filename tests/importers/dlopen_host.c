/*
 * The plainest FMU importer: a C program that links nothing but libc and
 * libdl (no libm, no Python), loads an FMU binary with dlopen(RTLD_NOW |
 * RTLD_LOCAL) and resolves its fmi2 functions. fmpy and fmusim have libm
 * loaded themselves and hide a binary that calls exp or tanh without
 * declaring libm; here such a binary fails to load ("undefined symbol").
 *
 *   dlopen_host LIBRARY cs|me=NX [GUID STEPS IN_VR IN_VALUE OUT_VR]
 *
 * cs: resolve the common and Co-Simulation functions, me=NX: also those of
 * Model Exchange (NX continuous states). With GUID: instantiate for
 * Co-Simulation, set IN_VR, run STEPS steps of 1 ms, print OUT_VR; with me=NX
 * also instantiate for Model Exchange and print the first derivative. Exit code 0 ok, 2 not loadable, 3 a
 * function missing, 4 an FMI call failed or a non-finite result.
 * Used by tests/test_fmu_importers.py.
 */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"

static const char *const COMMON[] = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate",
    "fmi2FreeInstance", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset", "fmi2GetReal", "fmi2GetInteger",
    "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean",
    "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", NULL
};
static const char *const COSIM[] = {
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus",
    "fmi2GetStringStatus", NULL
};
static const char *const MODEL_EXCHANGE[] = {
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates", "fmi2GetDerivatives",
    "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetNominalsOfContinuousStates", NULL
};

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    va_list ap;
    (void)env;
    printf("log %s %d %s: ", name, (int)status, category);
    va_start(ap, message);
    vprintf(message, ap);
    va_end(ap);
    printf("\n");
}

static int resolve(void *lib, const char *const names[])
{
    int i, missing = 0;
    for (i = 0; names[i]; i++) {
        if (!dlsym(lib, names[i])) {
            printf("missing %s\n", names[i]);
            missing++;
        }
    }
    return missing;
}

static int finite(double v) { return v == v && v - v == 0.0; }   /* isfinite without libm */

#define CHECK(call) do { fmi2Status st_ = (call); if (st_ > fmi2Warning) { \
    printf("failed %s: status %d\n", #call, (int)st_); return 4; } } while (0)

static int run(void *lib, const char *guid, int steps, fmi2ValueReference in_vr, double in_value,
               fmi2ValueReference out_vr, size_t nx)
{
    fmi2CallbackFunctions cb = { logger, calloc, free, NULL, NULL };
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)dlsym(lib, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)dlsym(lib, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = (fmi2EnterInitializationModeTYPE *)dlsym(lib, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *exit_ = (fmi2ExitInitializationModeTYPE *)dlsym(lib, "fmi2ExitInitializationMode");
    fmi2SetRealTYPE *set_real = (fmi2SetRealTYPE *)dlsym(lib, "fmi2SetReal");
    fmi2GetRealTYPE *get_real = (fmi2GetRealTYPE *)dlsym(lib, "fmi2GetReal");
    fmi2DoStepTYPE *do_step = (fmi2DoStepTYPE *)dlsym(lib, "fmi2DoStep");
    fmi2TerminateTYPE *terminate = (fmi2TerminateTYPE *)dlsym(lib, "fmi2Terminate");
    fmi2FreeInstanceTYPE *free_instance = (fmi2FreeInstanceTYPE *)dlsym(lib, "fmi2FreeInstance");
    fmi2Component c;
    double y = 0.0;
    int k;

    c = instantiate("host", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    if (!c) { printf("failed fmi2Instantiate\n"); return 4; }
    CHECK(setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(enter(c));
    CHECK(exit_(c));
    for (k = 0; k < steps; k++) {
        CHECK(set_real(c, &in_vr, 1, &in_value));
        CHECK(do_step(c, k * 1e-3, 1e-3, fmi2True));
    }
    CHECK(get_real(c, &out_vr, 1, &y));
    printf("out %.17g\n", y);
    CHECK(terminate(c));
    free_instance(c);
    if (!finite(y)) return 4;

    if (nx > 0) {
        fmi2NewDiscreteStatesTYPE *new_states = (fmi2NewDiscreteStatesTYPE *)dlsym(lib, "fmi2NewDiscreteStates");
        fmi2EnterContinuousTimeModeTYPE *continuous = (fmi2EnterContinuousTimeModeTYPE *)dlsym(lib, "fmi2EnterContinuousTimeMode");
        fmi2GetContinuousStatesTYPE *get_states = (fmi2GetContinuousStatesTYPE *)dlsym(lib, "fmi2GetContinuousStates");
        fmi2GetDerivativesTYPE *get_der = (fmi2GetDerivativesTYPE *)dlsym(lib, "fmi2GetDerivatives");
        fmi2EventInfo info;
        double x[64], dx[64];
        if (nx > 64) { printf("more than 64 states\n"); return 4; }
        c = instantiate("host_me", fmi2ModelExchange, guid, "", &cb, fmi2False, fmi2False);
        if (!c) { printf("failed fmi2Instantiate (ME)\n"); return 4; }
        CHECK(setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CHECK(enter(c));
        CHECK(exit_(c));
        CHECK(new_states(c, &info));
        CHECK(continuous(c));
        CHECK(set_real(c, &in_vr, 1, &in_value));
        CHECK(get_states(c, x, nx));
        CHECK(get_der(c, dx, nx));
        printf("derivative %.17g\n", dx[0]);
        CHECK(terminate(c));
        free_instance(c);
        if (!finite(dx[0])) return 4;
    }
    return 0;
}

int main(int argc, char **argv)
{
    void *lib;
    size_t nx = 0;
    int missing;
    if ((argc != 3 && argc != 8) || (strcmp(argv[2], "cs") && strncmp(argv[2], "me=", 3))) {
        fprintf(stderr, "usage: %s LIBRARY cs|me=NX [GUID STEPS IN_VR IN_VALUE OUT_VR]\n", argv[0]);
        return 1;
    }
    if (argv[2][0] == 'm') nx = (size_t)strtoul(argv[2] + 3, NULL, 10);
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        printf("dlopen failed: %s\n", dlerror());
        return 2;
    }
    printf("loaded %s\n", argv[1]);
    missing = resolve(lib, COMMON) + resolve(lib, COSIM) + (nx > 0 ? resolve(lib, MODEL_EXCHANGE) : 0);
    if (missing) return 3;
    printf("resolved\n");
    if (argc == 8) {
        int rc = run(lib, argv[3], atoi(argv[4]), (fmi2ValueReference)strtoul(argv[5], NULL, 10),
                     strtod(argv[6], NULL), (fmi2ValueReference)strtoul(argv[7], NULL, 10), nx);
        if (rc) return rc;
    }
    return 0;
}
