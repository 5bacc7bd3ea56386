/*
 * fmu_c_host.c - a minimal FMI 2.0 co-simulation host in plain C (no Python).
 *
 * Loads <fmu_dir>/binaries/linux64/<id>.so with dlopen(RTLD_NOW | RTLD_LOCAL),
 * as FMI tools do, and drives it. Used by tests/test_fmu_c_host.py (under
 * `env -i`: no PYTHONPATH, PYTHONHOME, LD_PRELOAD, not even PATH) and an
 * example of wiring the FaultManager into a C program.
 *
 *   fmu_c_host <fmu_dir> run N        N steps of synthetic inputs; prints outputs
 *   fmu_c_host <fmu_dir> cycles K     K x (instantiate, init, 20 steps, free); prints RSS
 *   fmu_c_host <fmu_dir> state N      save at N/2, continue to N, restore, redo; serialize
 *   fmu_c_host <fmu_dir> misuse       calls out of order, bad step sizes, NaN inputs
 *   fmu_c_host <fmu_dir> multi N      two instances, different inputs, independent
 *   fmu_c_host <fmu_dir> bench N      cost of one set/doStep/get round trip
 *   fmu_c_host <fmu_dir> coldstart    time from process start to an initialised instance (ms)
 *   fmu_c_host <fmu_dir> replay IN OUT   IN: CSV "time,<input names>" (u among them: u_available
 *                                    is set true); sets row k, steps from its time, writes every
 *                                    output (XML order, %.17g) to OUT: the initial row, then one per step
 *
 * Every line of output is "key value..."; the test parses them.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define F(name) fmi2##name##TYPE *name
typedef struct {
    void *h;
    F(Instantiate); F(FreeInstance); F(SetupExperiment); F(EnterInitializationMode);
    F(ExitInitializationMode); F(Terminate); F(DoStep); F(SetReal); F(GetReal); F(GetInteger);
    F(GetBoolean); F(SetBoolean); F(SetDebugLogging); F(GetFMUstate); F(SetFMUstate); F(FreeFMUstate);
    F(SerializedFMUstateSize); F(SerializeFMUstate); F(DeSerializeFMUstate); F(Reset);
} Api;

static Api api;
static char guid[128], resources_uri[4200], model_id[128];
static int log_count = 0, error_count = 0, quiet = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    char buf[4096];
    va_list ap;
    (void)env;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    log_count++;
    if (status >= fmi2Error) error_count++;
    if (!quiet) printf("log %s %d %s %s\n", name, (int)status, category ? category : "-", buf);
}

static fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    long n;
    char *b;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = malloc(n + 1);
    if (fread(b, 1, n, f) != (size_t)n) { fclose(f); free(b); return NULL; }
    b[n] = 0;
    fclose(f);
    return b;
}

static char *xml;

static int attr(const char *start, const char *key, char *out, size_t n)
{
    char pat[64];
    const char *p, *q, *end = strchr(start, '>');
    snprintf(pat, sizeof pat, " %s=\"", key);
    p = strstr(start, pat);
    if (!p || (end && p > end)) return -1;
    p += strlen(pat);
    q = strchr(p, '"');
    if (!q || (size_t)(q - p) >= n) return -1;
    memcpy(out, p, q - p);
    out[q - p] = 0;
    return 0;
}

static fmi2ValueReference vr_of(const char *name)
{
    char pat[160], buf[32];
    const char *p;
    snprintf(pat, sizeof pat, "name=\"%s\"", name);
    p = strstr(xml, pat);
    if (!p || attr(p - 1, "valueReference", buf, sizeof buf)) {
        fprintf(stderr, "no variable %s\n", name);
        exit(2);
    }
    return (fmi2ValueReference)strtoul(buf, NULL, 10);
}

static void load(const char *dir)
{
    char path[4096];
    const char *p;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    xml = slurp(path);
    if (!xml) { fprintf(stderr, "cannot read %s\n", path); exit(2); }
    p = strstr(xml, "<fmiModelDescription");
    if (attr(p, "guid", guid, sizeof guid)) exit(2);
    p = strstr(xml, "<CoSimulation");
    if (!p || attr(p, "modelIdentifier", model_id, sizeof model_id)) exit(2);
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, model_id);
    api.h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!api.h) { printf("dlopen_error %s\n", dlerror()); exit(3); }
#define L(name) *(void **)(&api.name) = dlsym(api.h, "fmi2" #name); if (!api.name) exit(4)
    L(Instantiate); L(FreeInstance); L(SetupExperiment); L(EnterInitializationMode);
    L(ExitInitializationMode); L(Terminate); L(DoStep); L(SetReal); L(GetReal); L(GetInteger);
    L(GetBoolean); L(SetBoolean); L(SetDebugLogging); L(GetFMUstate); L(SetFMUstate); L(FreeFMUstate);
    L(SerializedFMUstateSize); L(SerializeFMUstate); L(DeSerializeFMUstate); L(Reset);
    snprintf(resources_uri, sizeof resources_uri, "file://%s/resources", dir);
    printf("loaded %s guid %s\n", model_id, guid);
}

static const char *IN[] = {"p_S", "p_P", "p_A", "p_B", "T_P", "y_V", "y"};
static fmi2ValueReference in_vr[7], out_vr[4], int_vr[1], bool_vr[1];

static void vrs(void)
{
    int i;
    for (i = 0; i < 7; i++) in_vr[i] = vr_of(IN[i]);
    out_vr[0] = vr_of("y_C"); out_vr[1] = vr_of("y_hat"); out_vr[2] = vr_of("r_1"); out_vr[3] = vr_of("r_5");
    int_vr[0] = vr_of("fault_class");
    bool_vr[0] = vr_of("soft_sensor_active");
}

/* synthetic but plausible sensor values of a moving axis */
static void inputs(int k, double phase, double u[7])
{
    double t = k * 1e-3;
    double yv = 2e-4 * sin(2 * M_PI * 0.5 * t + phase);
    u[0] = 80e5; u[1] = 79.5e5;
    u[2] = 40e5 + 5e5 * sin(2 * M_PI * 0.5 * t + phase);
    u[3] = 30e5 - 5e5 * sin(2 * M_PI * 0.5 * t + phase);
    u[4] = 313.15; u[5] = yv;
    u[6] = 0.15 + 0.05 * sin(2 * M_PI * 0.5 * t + phase - 1.0);
}

static fmi2Component make(const char *name, int logging)
{
    fmi2Component c = api.Instantiate(name, fmi2CoSimulation, guid, resources_uri, &cb, fmi2False,
                                      logging ? fmi2True : fmi2False);
    if (!c) { printf("instantiate_failed\n"); exit(5); }
    return c;
}

static int init(fmi2Component c)
{
    int st = api.SetupExperiment(c, fmi2False, 0, 0.0, fmi2False, 0);
    if (st == fmi2OK) st = api.EnterInitializationMode(c);
    if (st == fmi2OK) st = api.ExitInitializationMode(c);
    return st;
}

static int step(fmi2Component c, int k, double phase)
{
    double u[7];
    int st;
    inputs(k, phase, u);
    st = api.SetReal(c, in_vr, 7, u);
    if (st == fmi2OK) st = api.DoStep(c, k * 1e-3, 1e-3, fmi2True);
    return st;
}

static void print_out(const char *tag, fmi2Component c)
{
    double y[4];
    fmi2Integer fc;
    fmi2Boolean ss;
    api.GetReal(c, out_vr, 4, y);
    api.GetInteger(c, int_vr, 1, &fc);
    api.GetBoolean(c, bool_vr, 1, &ss);
    printf("%s %.17g %.17g %.17g %.17g %d %d\n", tag, y[0], y[1], y[2], y[3], (int)fc, (int)ss);
}

static long rss_kb(void)
{
    long pages = 0, rss = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (f) { if (fscanf(f, "%ld %ld", &pages, &rss) != 2) rss = 0; fclose(f); }
    return rss * 4;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* every output of the modelDescription, in its order: name, value reference, type (R, I, B) */
#define MAX_OUT 512
static int n_outs;
static char out_name[MAX_OUT][128], out_type[MAX_OUT];
static fmi2ValueReference out_ref[MAX_OUT];

static void outputs_of_xml(void)
{
    const char *p = xml;
    char buf[128];
    while ((p = strstr(p, "<ScalarVariable")) && n_outs < MAX_OUT) {
        const char *body = strchr(p, '>');
        if (!body) break;
        if (!attr(p, "causality", buf, sizeof buf) && !strcmp(buf, "output")) {
            const char *t = strchr(body, '<');
            attr(p, "name", out_name[n_outs], sizeof out_name[0]);
            attr(p, "valueReference", buf, sizeof buf);
            out_ref[n_outs] = (fmi2ValueReference)strtoul(buf, NULL, 10);
            out_type[n_outs] = (t && !strncmp(t, "<Real", 5)) ? 'R' : (t && !strncmp(t, "<Integer", 8)) ? 'I' : 'B';
            n_outs++;
        }
        p = body;
    }
}

static void write_outputs(FILE *f, double t, fmi2Component c)
{
    int i;
    fprintf(f, "%.17g", t);
    for (i = 0; i < n_outs; i++) {
        fmi2Real r;
        fmi2Integer v;
        fmi2Boolean b;
        if (out_type[i] == 'R') { api.GetReal(c, &out_ref[i], 1, &r); fprintf(f, ",%.17g", r); }
        else if (out_type[i] == 'I') { api.GetInteger(c, &out_ref[i], 1, &v); fprintf(f, ",%d", (int)v); }
        else { api.GetBoolean(c, &out_ref[i], 1, &b); fprintf(f, ",%d", (int)b); }
    }
    fprintf(f, "\n");
}

static int replay(const char *in_path, const char *out_path)
{
    char *text = slurp(in_path), *line, *save = NULL, *tok, *s2;
    fmi2ValueReference in_refs[64];
    double row[65];
    int n_in = 0, k = 0, st, i;
    FILE *out = fopen(out_path, "w");
    fmi2Component c;
    if (!text || !out) { fprintf(stderr, "cannot open %s or %s\n", in_path, out_path); return 2; }
    outputs_of_xml();
    line = strtok_r(text, "\n", &save);
    for (tok = strtok_r(line, ",", &s2), tok = strtok_r(NULL, ",", &s2); tok && n_in < 64;
         tok = strtok_r(NULL, ",", &s2)) {
        in_refs[n_in++] = vr_of(tok);
    }
    c = make("replay", 0);
    st = api.SetupExperiment(c, fmi2False, 0, 0.0, fmi2False, 0);
    if (st == fmi2OK) st = api.EnterInitializationMode(c);
    if (strstr(xml, "name=\"u_available\"") && strstr(xml, "name=\"u\"")) {
        for (i = 0; i < n_in; i++)
            if (in_refs[i] == vr_of("u")) { /* the valve command is given: the spool residual runs */
                fmi2ValueReference ua = vr_of("u_available");
                fmi2Boolean yes = fmi2True;
                if (st == fmi2OK) st = api.SetBoolean(c, &ua, 1, &yes);
            }
    }
    fprintf(out, "time");
    for (i = 0; i < n_outs; i++) fprintf(out, ",%s", out_name[i]);
    fprintf(out, "\n");
    while (st == fmi2OK && (line = strtok_r(NULL, "\n", &save))) {
        for (i = 0, tok = strtok_r(line, ",", &s2); tok && i <= n_in; tok = strtok_r(NULL, ",", &s2), i++)
            row[i] = strtod(tok, NULL);
        if (i != n_in + 1) { fprintf(stderr, "bad row %d\n", k); return 2; }
        st = api.SetReal(c, in_refs, n_in, row + 1);
        if (k == 0) {
            if (st == fmi2OK) st = api.ExitInitializationMode(c);
            write_outputs(out, row[0], c);
        }
        if (st == fmi2OK) st = api.DoStep(c, row[0], 1e-3, fmi2True);
        if (st == fmi2OK) write_outputs(out, row[0] + 1e-3, c);
        k++;
    }
    fclose(out);
    printf("replay_steps %d\n", k);
    printf("replay_status %d\n", st);
    api.Terminate(c);
    api.FreeInstance(c);
    return st == fmi2OK ? 0 : 6;
}

int main(int argc, char **argv)
{
    const char *mode;
    int n, k;
    double t_start = now();
    if (argc < 3) { fprintf(stderr, "usage: %s fmu_dir mode [n]\n", argv[0]); return 2; }
    mode = argv[2];
    n = argc > 3 ? atoi(argv[3]) : 100;
    load(argv[1]);
    vrs();

    if (!strcmp(mode, "coldstart")) {
        fmi2Component c = make("cold", 0);
        int st = init(c);
        double t1 = now();
        printf("init %d\n", st);
        printf("coldstart_ms %.3f\n", (t1 - t_start) * 1e3);
        api.FreeInstance(c);
    } else if (!strcmp(mode, "replay")) {
        if (argc < 5) { fprintf(stderr, "replay IN OUT\n"); return 2; }
        return replay(argv[3], argv[4]);
    } else if (!strcmp(mode, "run")) {
        fmi2Component c = make("run", argc > 4);
        printf("init %d\n", init(c));
        for (k = 0; k < n; k++)
            if (step(c, k, 0.0) != fmi2OK) { printf("step_failed %d\n", k); return 6; }
        print_out("out", c);
        printf("terminate %d\n", api.Terminate(c));
        api.FreeInstance(c);
    } else if (!strcmp(mode, "cycles")) {
        long r0 = 0;
        int warm = 20;
        quiet = 1;
        for (k = 0; k < n + warm; k++) {
            fmi2Component c;
            int j;
            if (k == warm) r0 = rss_kb();
            c = make("cycle", 0);
            if (init(c) != fmi2OK) { printf("init_failed %d\n", k); return 6; }
            for (j = 0; j < 20; j++) step(c, j, 0.0);
            api.Terminate(c);
            api.FreeInstance(c);
            if (k >= warm && (k - warm) % 100 == 0) printf("rss %d %ld\n", k - warm, rss_kb());
        }
        printf("rss_growth_kb %ld\n", rss_kb() - r0);
        printf("errors %d\n", error_count);
    } else if (!strcmp(mode, "state")) {
        fmi2Component c = make("state", 0), c2;
        fmi2FMUstate s = NULL, s2 = NULL;
        size_t size = 0;
        fmi2Byte *bytes;
        init(c);
        for (k = 0; k < n / 2; k++) step(c, k, 0.0);
        printf("get_state %d\n", api.GetFMUstate(c, &s));
        for (k = n / 2; k < n; k++) step(c, k, 0.0);
        print_out("first", c);
        printf("set_state %d\n", api.SetFMUstate(c, s));
        for (k = n / 2; k < n; k++) step(c, k, 0.0);
        print_out("again", c);
        printf("size_state %d\n", api.SerializedFMUstateSize(c, s, &size));
        bytes = malloc(size);
        printf("serialize %d %zu\n", api.SerializeFMUstate(c, s, bytes, size), size);
        c2 = make("fresh", 0);
        init(c2);
        printf("deserialize %d\n", api.DeSerializeFMUstate(c2, bytes, size, &s2));
        printf("set_state_fresh %d\n", api.SetFMUstate(c2, s2));
        for (k = n / 2; k < n; k++) step(c2, k, 0.0);
        print_out("fresh", c2);
        api.FreeFMUstate(c, &s);
        api.FreeFMUstate(c2, &s2);
        free(bytes);
        api.FreeInstance(c);
        api.FreeInstance(c2);
    } else if (!strcmp(mode, "misuse")) {
        /* each refused call is tried on a freshly reset instance: an fmi2Error
           puts an FMI 2.0 FMU into its error state */
        fmi2Component c = make("misuse", 0);
        double u[7], big = 1.0;
        fmi2ValueReference bad = out_vr[0];
#define FRESH() do { api.Reset(c); init(c); } while (0)
        printf("step_before_init %d\n", api.DoStep(c, 0.0, 1e-3, fmi2True));
        printf("exit_before_enter %d\n", api.ExitInitializationMode(c));
        printf("init %d\n", init(c));
        printf("enter_twice %d\n", api.EnterInitializationMode(c));
        printf("step_zero %d\n", api.DoStep(c, 0.0, 0.0, fmi2True));
        printf("step_negative %d\n", api.DoStep(c, 0.0, -1e-3, fmi2True));
        printf("step_nan %d\n", api.DoStep(c, 0.0, NAN, fmi2True));
        printf("step_ok %d\n", step(c, 0, 0.0));
        inputs(1, 0.0, u);
        u[6] = NAN; u[2] = INFINITY; u[5] = -INFINITY;
        api.SetReal(c, in_vr, 7, u);
        printf("step_nan_inputs %d\n", api.DoStep(c, 1e-3, 1e-3, fmi2True));
        print_out("after_nan", c);
        for (k = 2; k < 200; k++) {
            inputs(k, 0.0, u);
            u[6] = NAN;
            api.SetReal(c, in_vr, 7, u);
            api.DoStep(c, k * 1e-3, 1e-3, fmi2True);
        }
        print_out("after_nan_200", c);
        printf("set_output %d\n", api.SetReal(c, &bad, 1, &big));
        printf("step_in_error_state %d\n", api.DoStep(c, 0.2, 1e-3, fmi2True));
        printf("reset %d\n", api.Reset(c));
        printf("init_after_reset %d\n", init(c));
        printf("step_after_reset %d\n", step(c, 0, 0.0));
        printf("step_wrong_size %d\n", api.DoStep(c, 1e-3, 2e-3, fmi2True));
        FRESH();
        printf("step_after_second_reset %d\n", step(c, 0, 0.0));
        printf("terminate %d\n", api.Terminate(c));
        printf("step_after_terminate %d\n", api.DoStep(c, 1e-3, 1e-3, fmi2True));
        api.FreeInstance(c);
        printf("bad_guid %d\n", api.Instantiate("x", fmi2CoSimulation, "{nope}", resources_uri, &cb,
                                                 fmi2False, fmi2False) == NULL);
        printf("model_exchange %d\n", api.Instantiate("x", fmi2ModelExchange, guid, resources_uri, &cb,
                                                 fmi2False, fmi2False) == NULL);
        printf("errors %d\n", error_count);
    } else if (!strcmp(mode, "multi")) {
        fmi2Component a = make("a", 0), b = make("b", 0), a2 = make("a2", 0);
        init(a); init(b); init(a2);
        for (k = 0; k < n; k++) {
            step(a, k, 0.0);
            step(b, k, 1.5);
        }
        for (k = 0; k < n; k++) step(a2, k, 0.0);
        print_out("a", a);
        print_out("b", b);
        print_out("a2", a2);
        api.FreeInstance(a); api.FreeInstance(b); api.FreeInstance(a2);
    } else if (!strcmp(mode, "bench")) {
        fmi2Component c = make("bench", 0);
        double t0, y[4];
        init(c);
        for (k = 0; k < 500; k++) step(c, k, 0.0);
        t0 = now();
        for (k = 500; k < 500 + n; k++) {
            step(c, k, 0.0);
            api.GetReal(c, out_vr, 4, y);
        }
        printf("us_per_step %.3f\n", (now() - t0) / n * 1e6);
        api.FreeInstance(c);
    } else {
        fprintf(stderr, "unknown mode %s\n", mode);
        return 2;
    }
    return 0;
}
