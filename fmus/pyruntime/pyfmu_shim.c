/*
 * pyfmu_shim.c - the binary of a Python-backed FMU (FMI 2.0 Co-Simulation).
 *
 * pythonfmu's runtime (libpythonfmu-export.so, shipped next to this library as
 * <MODEL_IDENTIFIER>_pythonfmu.so) embeds Python, but its Linux build has no
 * DT_NEEDED on libpython, leaves the interpreter's home to chance and turns
 * every Python exception into a dangling instance.  This shim is what the host
 * loads (binaries/linux64/<MODEL_IDENTIFIER>.so).  It
 *
 *   1. loads the libpython of the environment the FMU was built from with
 *      RTLD_GLOBAL (so C extension modules such as numpy resolve their Python
 *      symbols even though the host loaded the FMU with RTLD_LOCAL), unless the
 *      host process already has Python (then it uses that one);
 *   2. initialises that interpreter itself, isolated from PYTHONPATH,
 *      PYTHONHOME and the PATH, with the environment's executable so that
 *      sys.prefix, the standard library and site-packages are the build
 *      environment's (resources/python.cfg; <ID>_PYTHON / <ID>_LIBPYTHON
 *      override it), before pythonfmu's runtime sees Py_IsInitialized();
 *   3. forwards every fmi2 call to the runtime, enforcing the FMI 2.0
 *      co-simulation state machine, refusing non-positive or non-finite step
 *      sizes, checking the GUID, and turning errors reported by the Python
 *      facade (through the log channel) into fmi2Error;
 *   4. always reports errors to the host's logger, other messages only when
 *      debug logging is on for their category;
 *   5. never lets a crashed Python instance take the host down: after the
 *      runtime reported a Python exception the instance is refused and its
 *      Python object is leaked rather than freed twice;
 *   6. serves the per-step calls itself once the instance is initialised (the
 *      "fast path", see fast_attach): the facade keeps its Real, Integer and
 *      Boolean values in C arrays it hands to the shim, so fmi2Set/GetReal,
 *      Integer, Boolean of inputs and outputs are memory copies here, and
 *      fmi2DoStep is one Python call of the facade's do_step. pythonfmu's
 *      runtime would build Python lists of value references and values and
 *      make two Python calls for each of them (docs/performance.md).
 *      <MODEL_IDENTIFIER>_NO_FASTPATH=1 in the environment turns it off.
 *
 * Only dlopen/dlsym are used for Python: this library has no undefined Python
 * symbols and loads in any host.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <Python.h> /* types and struct layouts only; every call goes through dlsym */

#include "fmi2Functions.h"

#ifndef MODEL_IDENTIFIER
#error "compile with -DMODEL_IDENTIFIER=<modelIdentifier>"
#endif
#define STR2(x) #x
#define STR(x) STR2(x)
#define MID STR(MODEL_IDENTIFIER)

/* ------------------------------------------------------------------------ */
/* the forwarded runtime                                                     */

typedef struct {
    void *handle;
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetDebugLoggingTYPE *SetDebugLogging;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2ResetTYPE *Reset;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2GetBooleanTYPE *GetBoolean;
    fmi2GetStringTYPE *GetString;
    fmi2SetRealTYPE *SetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2SetBooleanTYPE *SetBoolean;
    fmi2SetStringTYPE *SetString;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
    fmi2DoStepTYPE *DoStep;
} Runtime;

static Runtime rt;
static int rt_loaded = 0;
static int py_ready = 0;
static pthread_mutex_t init_lock = PTHREAD_MUTEX_INITIALIZER;

typedef enum {
    S_INSTANTIATED = 0,
    S_INIT_MODE,
    S_STEP_COMPLETE,
    S_TERMINATED,
    S_ERROR,
    S_BROKEN /* the runtime reported a Python exception: unusable, never freed */
} Mode;

static const char *mode_name[] = {"instantiated", "initialization mode", "step complete",
                                  "terminated", "error", "broken"};

#define MAX_CATEGORIES 32

struct Shim;

/* One instance of the runtime. pythonfmu's fmi2Instantiate leaks about 1 kB
   of Python objects each time (its class lookup never releases the MRO list
   and the repr strings it builds); fmi2Reset does not. So a freed instance
   is reset and kept for the next fmi2Instantiate of the same FMU. */
typedef struct Slot {
    fmi2Component inner;
    fmi2CallbackFunctions cb;        /* handed to the runtime; componentEnvironment = this slot */
    struct Shim *owner;              /* NULL while pooled */
    char *resource_uri;
    int python_exception;
    struct Slot *next;
} Slot;

#define POOL_MAX 64
static Slot *pool = NULL;
static int pool_size = 0;

typedef struct Shim {
    fmi2Component inner;
    Slot *slot;
    fmi2CallbackFunctions host;      /* copy of the host's callbacks */
    char *instance_name;
    Mode mode;
    int error_flag;                  /* set by the log channel during one call */
    int python_exception;            /* the runtime itself caught a Python exception */
    int logging_on;
    size_t n_categories;             /* 0 = all categories */
    char *categories[MAX_CATEGORIES];
    /* the fast path (attached after fmi2ExitInitializationMode, see fast_attach) */
    PyObject *fast_step;             /* the facade's bound _fast_step(t, h) -> True if no message */
    double *R; size_t nR;            /* the facade's value arrays, indexed by value reference */
    int *I; size_t nI;
    int *B; size_t nB;
    unsigned char *settable_R;       /* nR flags: settable in step mode (inputs, tunable parameters) */
} Shim;

typedef struct {
    Mode mode;
    fmi2FMUstate inner;
} ShimState;

/* ------------------------------------------------------------------------ */
/* logging                                                                   */

/* The host's logger takes a printf format. Hosts that format get the text back
   from "%%"; hosts that print the message as it is see it unchanged unless it
   contains '%'. (Passing "%s" plus the text breaks the latter.) */
static void forward(const fmi2CallbackFunctions *f, const char *name, fmi2Status status, const char *category,
                    const char *msg)
{
    char buf[4096];
    size_t i = 0;
    if (!f || !f->logger) return;
    for (; *msg && i + 2 < sizeof buf; msg++) {
        if (*msg == '%') buf[i++] = '%';
        buf[i++] = *msg;
    }
    buf[i] = 0;
    f->logger(f->componentEnvironment, name ? name : "", status, category, buf);
}

static void host_log(Shim *s, fmi2Status status, const char *category, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    if (!s || !s->host.logger) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    forward(&s->host, s->instance_name, status, category, buf);
}

static int category_enabled(const Shim *s, const char *category)
{
    size_t i;
    if (!s->logging_on) return 0;
    if (s->n_categories == 0) return 1;
    for (i = 0; i < s->n_categories; i++) {
        if (strcmp(s->categories[i], "logAll") == 0) return 1;
        if (category && strcmp(s->categories[i], category) == 0) return 1;
    }
    return 0;
}

/* the runtime's logger callback: componentEnvironment is our Slot */
static void inner_logger(fmi2ComponentEnvironment env, fmi2String instanceName, fmi2Status status,
                         fmi2String category, fmi2String message, ...)
{
    Slot *slot = (Slot *)env;
    Shim *s;
    (void)instanceName;
    if (!slot) return;
    if (status == fmi2Fatal && message && strstr(message, "py exception")) slot->python_exception = 1;
    s = slot->owner;
    if (!s) return; /* pooled: nobody to tell */
    if (!category || !*category) category = (status >= fmi2Error) ? "logStatusError" : "logAll";
    if (status >= fmi2Error) {
        s->error_flag = 1;
        if (slot->python_exception) s->python_exception = 1;
        forward(&s->host, s->instance_name, fmi2Error,
                strcmp(category, "logStatusFatal") == 0 ? "logStatusError" : category, message ? message : "");
        return;
    }
    if (category_enabled(s, category)) forward(&s->host, s->instance_name, status, category, message ? message : "");
}

/* errors before there is a Shim (instantiate) */
static void early_log(const fmi2CallbackFunctions *f, fmi2String name, const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    if (!f || !f->logger) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    forward(f, name, fmi2Error, "logStatusError", buf);
}

/* ------------------------------------------------------------------------ */
/* paths and configuration                                                   */

static char *uri_to_path(const char *uri)
{
    const char *p = uri;
    char *out, *o;
    if (!uri) return NULL;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
    out = o = malloc(strlen(p) + 2);
    if (!out) return NULL;
    while (*p) {
        if (p[0] == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            *o++ = (char)strtol(hex, NULL, 16);
            p += 3;
        } else {
            *o++ = *p++;
        }
    }
    while (o > out + 1 && o[-1] == '/') o--; /* no trailing slash */
    *o = 0;
    return out;
}

static char *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf) {
        buf[n] = 0;
        if (len) *len = (size_t)n;
    }
    return buf;
}

/* value of "key=value" in a small config text; malloc'ed or NULL */
static char *cfg_value(const char *text, const char *key)
{
    size_t k = strlen(key);
    const char *p = text;
    while (p && *p) {
        const char *eol = strchr(p, '\n');
        size_t n = eol ? (size_t)(eol - p) : strlen(p);
        if (n > k && strncmp(p, key, k) == 0 && p[k] == '=') {
            char *v = malloc(n - k);
            memcpy(v, p + k + 1, n - k - 1);
            v[n - k - 1] = 0;
            if (n - k - 1 > 0 && v[n - k - 2] == '\r') v[n - k - 2] = 0;
            return v;
        }
        p = eol ? eol + 1 : NULL;
    }
    return NULL;
}

static char *env_override(const char *suffix)
{
    char name[128];
    const char *v;
    size_t i;
    snprintf(name, sizeof name, "%s_%s", MID, suffix);
    for (i = 0; name[i]; i++)
        if (name[i] >= 'a' && name[i] <= 'z') name[i] = (char)(name[i] - 'a' + 'A');
    v = getenv(name);
    return (v && *v) ? strdup(v) : NULL;
}

/* ------------------------------------------------------------------------ */
/* Python                                                                    */

#define PYSYM(h, name) ((__typeof__(&name))dlsym(h, #name))

static int start_python(const char *resources, char *err, size_t errlen)
{
    char path[4096];
    char *cfg, *libpython, *executable;
    void *h;
    int (*is_init)(void);

    /* a host that is itself a Python process (or links libpython) already has
       the symbols in its global scope: use its interpreter */
    is_init = (int (*)(void))dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (is_init && is_init()) return 0;

    snprintf(path, sizeof path, "%s/python.cfg", resources);
    cfg = read_file(path, NULL);
    if (!cfg) {
        snprintf(err, errlen, "cannot read %s: %s", path, strerror(errno));
        return -1;
    }
    libpython = env_override("LIBPYTHON");
    if (!libpython) libpython = cfg_value(cfg, "libpython");
    executable = env_override("PYTHON");
    if (!executable) executable = cfg_value(cfg, "executable");
    free(cfg);
    if (!libpython || !executable) {
        snprintf(err, errlen, "%s/python.cfg lacks libpython= or executable=", resources);
        free(libpython);
        free(executable);
        return -1;
    }

    if (access(executable, X_OK) != 0) {
        snprintf(err, errlen, "the Python environment's interpreter %s does not exist (%s; set %s_PYTHON to "
                 "the bin/python of an environment with this FMU's packages)", executable, strerror(errno), MID);
        free(libpython);
        free(executable);
        return -1;
    }
    if (is_init) {
        h = RTLD_DEFAULT; /* linked but not initialised: initialise that one */
    } else {
        h = dlopen(libpython, RTLD_NOW | RTLD_GLOBAL);
        if (!h) {
            snprintf(err, errlen, "cannot load the Python library %s (set %s_LIBPYTHON to another): %s",
                     libpython, MID, dlerror());
            free(libpython);
            free(executable);
            return -1;
        }
    }
    {
        const char *(*get_version)(void) = PYSYM(h, Py_GetVersion);
        PyStatus (*pre_init)(const PyPreConfig *) = PYSYM(h, Py_PreInitialize);
        void (*pre_isolated)(PyPreConfig *) = PYSYM(h, PyPreConfig_InitIsolatedConfig);
        void (*cfg_isolated)(PyConfig *) = PYSYM(h, PyConfig_InitIsolatedConfig);
        PyStatus (*set_str)(PyConfig *, wchar_t **, const char *) = PYSYM(h, PyConfig_SetBytesString);
        PyStatus (*init_cfg)(const PyConfig *) = PYSYM(h, Py_InitializeFromConfig);
        void (*cfg_clear)(PyConfig *) = PYSYM(h, PyConfig_Clear);
        int (*status_exc)(PyStatus) = PYSYM(h, PyStatus_Exception);
        PyThreadState *(*save_thread)(void) = PYSYM(h, PyEval_SaveThread);
        int (*initialized)(void) = PYSYM(h, Py_IsInitialized);
        PyPreConfig pre;
        PyConfig config;
        PyStatus st;
        char want[16];

        if (!get_version || !pre_init || !pre_isolated || !cfg_isolated || !set_str || !init_cfg ||
            !cfg_clear || !status_exc || !save_thread || !initialized) {
            snprintf(err, errlen, "%s is not a usable Python library (missing symbols)", libpython);
            goto fail;
        }
        snprintf(want, sizeof want, "%d.%d.", PY_MAJOR_VERSION, PY_MINOR_VERSION);
        if (strncmp(get_version(), want, strlen(want)) != 0) {
            snprintf(err, errlen, "%s is Python %.8s; this FMU was built for Python %d.%d", libpython,
                     get_version(), PY_MAJOR_VERSION, PY_MINOR_VERSION);
            goto fail;
        }
        if (initialized()) goto done;

        /* isolated: ignore PYTHON* variables, no user site, no locale coercion
           (the host's environment stays untouched); UTF-8 for file names */
        pre_isolated(&pre);
        pre.utf8_mode = 1;
        st = pre_init(&pre);
        if (status_exc(st)) {
            snprintf(err, errlen, "Py_PreInitialize failed: %s", st.err_msg ? st.err_msg : "?");
            goto fail;
        }
        cfg_isolated(&config);
        config.site_import = 1;         /* site-packages (and .pth files) of the environment */
        config.install_signal_handlers = 0;
        config.parse_argv = 0;
        config.pathconfig_warnings = 0;
        /* the environment's interpreter: getpath derives home, prefix (a venv's
           pyvenv.cfg), the standard library and site-packages from it */
        st = set_str(&config, &config.executable, executable);
        if (!status_exc(st)) st = set_str(&config, &config.program_name, executable);
        if (status_exc(st)) {
            snprintf(err, errlen, "PyConfig: %s", st.err_msg ? st.err_msg : "?");
            cfg_clear(&config);
            goto fail;
        }
        st = init_cfg(&config);
        cfg_clear(&config);
        if (status_exc(st)) {
            snprintf(err, errlen, "Python initialisation failed (executable %s): %s", executable,
                     st.err_msg ? st.err_msg : "?");
            goto fail;
        }
        save_thread(); /* release the GIL; the runtime takes it per call */
    }
done:
    free(libpython);
    free(executable);
    return 0;
fail:
    free(libpython);
    free(executable);
    return -1;
}

static void (*rt_finalize)(void) = NULL;

static void finalize_runtime_early(void)
{
    if (rt_finalize) rt_finalize();
}

#define RTSYM(name)                                                           \
    do {                                                                      \
        *(void **)(&rt.name) = dlsym(rt.handle, "fmi2" #name);                \
        if (!rt.name) {                                                       \
            snprintf(err, errlen, "runtime lacks fmi2" #name);                \
            return -1;                                                        \
        }                                                                     \
    } while (0)

static int load_runtime(char *err, size_t errlen)
{
    Dl_info info;
    char path[4096];
    char *slash;
    if (rt_loaded) return 0;
    if (!dladdr((void *)&load_runtime, &info) || !info.dli_fname) {
        snprintf(err, errlen, "cannot locate the FMU's binary");
        return -1;
    }
    snprintf(path, sizeof path, "%s", info.dli_fname);
    slash = strrchr(path, '/');
    if (slash) *slash = 0; else snprintf(path, sizeof path, ".");
    strncat(path, "/" MID "_pythonfmu.so", sizeof path - strlen(path) - 1);
    /* never unload this library: Python and its extension modules cannot be
       unloaded, and pooled runtime instances live here */
    if (!dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE)) {
        snprintf(err, errlen, "cannot pin %s: %s", info.dli_fname, dlerror());
        return -1;
    }
    /* not RTLD_NODELETE: glibc would then run the runtime's static destructors
       before its own unload hook at exit, which touches them (use after free).
       Our handle is never closed, so the runtime stays loaded anyway. */
    rt.handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!rt.handle) {
        snprintf(err, errlen, "cannot load the pythonfmu runtime %s: %s", path, dlerror());
        return -1;
    }
    RTSYM(Instantiate); RTSYM(FreeInstance); RTSYM(SetDebugLogging); RTSYM(SetupExperiment);
    RTSYM(EnterInitializationMode); RTSYM(ExitInitializationMode); RTSYM(Terminate); RTSYM(Reset);
    RTSYM(GetReal); RTSYM(GetInteger); RTSYM(GetBoolean); RTSYM(GetString);
    RTSYM(SetReal); RTSYM(SetInteger); RTSYM(SetBoolean); RTSYM(SetString);
    RTSYM(GetFMUstate); RTSYM(SetFMUstate); RTSYM(FreeFMUstate); RTSYM(SerializedFMUstateSize);
    RTSYM(SerializeFMUstate); RTSYM(DeSerializeFMUstate); RTSYM(DoStep);
    /* pythonfmu's runtime, still loaded at exit, has its static shared_ptr
       destroyed by an exit handler and then resets it again in its ELF
       destructor: a use after free that corrupts the heap. Reset it first
       (atexit handlers run last-registered first). */
    *(void **)(&rt_finalize) = dlsym(rt.handle, "finalizePythonInterpreter");
    if (rt_finalize) atexit(finalize_runtime_early);
    rt_loaded = 1;
    return 0;
}

static int check_guid(const char *resources, const char *guid, char *err, size_t errlen)
{
    char path[4096];
    char *xml, *p, *q;
    int ok;
    snprintf(path, sizeof path, "%s/modelDescription.xml", resources);
    xml = read_file(path, NULL);
    if (!xml) {
        snprintf(err, errlen, "cannot read %s", path);
        return -1;
    }
    p = strstr(xml, " guid=\"");
    q = p ? strchr(p + 7, '"') : NULL;
    ok = p && q && guid && (size_t)(q - p - 7) == strlen(guid) && strncmp(p + 7, guid, strlen(guid)) == 0;
    if (!ok) {
        if (p && q) *q = 0;
        snprintf(err, errlen, "GUID mismatch: host passed %s, this FMU is %s", guid ? guid : "(null)",
                 p ? p + 7 : "(unknown)");
    }
    free(xml);
    return ok ? 0 : -1;
}

/* ------------------------------------------------------------------------ */
/* the fast path                                                             */

static struct {
    int ok;
    PyGILState_STATE (*Ensure)(void);
    void (*Release)(PyGILState_STATE);
    int (*IsInitialized)(void);
    PyObject *(*ImportModule)(const char *);
    PyObject *(*GetAttrString)(PyObject *, const char *);
    PyObject *(*CallObject)(PyObject *, PyObject *);
    PyObject *(*CallFunction)(PyObject *, const char *, ...);
    PyObject *(*TupleGetItem)(PyObject *, Py_ssize_t);
    Py_ssize_t (*TupleSize)(PyObject *);
    void *(*LongAsVoidPtr)(PyObject *);
    Py_ssize_t (*LongAsSsize_t)(PyObject *);
    char *(*BytesAsString)(PyObject *);
    Py_ssize_t (*BytesSize)(PyObject *);
    int (*IsTrue)(PyObject *);
    PyObject *(*ErrOccurred)(void);
    void (*ErrClear)(void);
    void (*DecRef)(PyObject *);
} py;
static char fast_module[512]; /* "<module>_pkg.xmlslave", from resources/slavemodule.txt */
static pthread_mutex_t attach_lock = PTHREAD_MUTEX_INITIALIZER;

static void fast_init(const char *resources)
{
    char path[4096], *text;
    size_t n;
    void *h = RTLD_DEFAULT;
    if (py.ok || fast_module[0]) return;
    snprintf(path, sizeof path, "%s/slavemodule.txt", resources);
    text = read_file(path, NULL);
    if (!text) return;
    n = strcspn(text, "\r\n \t");
    text[n] = 0;
    snprintf(fast_module, sizeof fast_module, "%s_pkg.xmlslave", text);
    free(text);
    *(void **)&py.Ensure = dlsym(h, "PyGILState_Ensure");
    *(void **)&py.Release = dlsym(h, "PyGILState_Release");
    *(void **)&py.IsInitialized = dlsym(h, "Py_IsInitialized");
    *(void **)&py.ImportModule = dlsym(h, "PyImport_ImportModule");
    *(void **)&py.GetAttrString = dlsym(h, "PyObject_GetAttrString");
    *(void **)&py.CallObject = dlsym(h, "PyObject_CallObject");
    *(void **)&py.CallFunction = dlsym(h, "PyObject_CallFunction");
    *(void **)&py.TupleGetItem = dlsym(h, "PyTuple_GetItem");
    *(void **)&py.TupleSize = dlsym(h, "PyTuple_Size");
    *(void **)&py.LongAsVoidPtr = dlsym(h, "PyLong_AsVoidPtr");
    *(void **)&py.LongAsSsize_t = dlsym(h, "PyLong_AsSsize_t");
    *(void **)&py.BytesAsString = dlsym(h, "PyBytes_AsString");
    *(void **)&py.BytesSize = dlsym(h, "PyBytes_Size");
    *(void **)&py.IsTrue = dlsym(h, "PyObject_IsTrue");
    *(void **)&py.ErrOccurred = dlsym(h, "PyErr_Occurred");
    *(void **)&py.ErrClear = dlsym(h, "PyErr_Clear");
    *(void **)&py.DecRef = dlsym(h, "Py_DecRef");
    py.ok = py.Ensure && py.Release && py.IsInitialized && py.ImportModule && py.GetAttrString &&
            py.CallObject && py.CallFunction && py.TupleGetItem && py.TupleSize && py.LongAsVoidPtr &&
            py.LongAsSsize_t && py.BytesAsString && py.BytesSize && py.IsTrue && py.ErrOccurred &&
            py.ErrClear && py.DecRef;
}

static int fast_disabled(void)
{
    char *v = env_override("NO_FASTPATH");
    int off = v && strcmp(v, "0") != 0;
    free(v);
    return off;
}

/* Called with attach_lock held, right after the facade's exit_initialization_mode
   succeeded: the facade parked itself in xmlslave._FAST (its module is private to
   this FMU), _fast_claim() hands over (step, R address, nR, I address, nI,
   B address, nB, settable flags of R) and clears it. */
static void fast_attach(Shim *s)
{
    PyGILState_STATE g;
    PyObject *mod, *claim, *r;
    if (!py.ok || s->fast_step || fast_disabled()) return;
    g = py.Ensure();
    mod = py.ImportModule(fast_module);
    claim = mod ? py.GetAttrString(mod, "_fast_claim") : NULL;
    r = claim ? py.CallObject(claim, NULL) : NULL;
    if (r && py.TupleSize(r) == 8) {
        PyObject *flags = py.TupleGetItem(r, 7);
        Py_ssize_t nf = py.BytesSize(flags);
        s->R = (double *)py.LongAsVoidPtr(py.TupleGetItem(r, 1));
        s->nR = (size_t)py.LongAsSsize_t(py.TupleGetItem(r, 2));
        s->I = (int *)py.LongAsVoidPtr(py.TupleGetItem(r, 3));
        s->nI = (size_t)py.LongAsSsize_t(py.TupleGetItem(r, 4));
        s->B = (int *)py.LongAsVoidPtr(py.TupleGetItem(r, 5));
        s->nB = (size_t)py.LongAsSsize_t(py.TupleGetItem(r, 6));
        s->settable_R = (nf >= 0 && (size_t)nf == s->nR) ? malloc(s->nR + 1) : NULL;
        if (s->settable_R && !py.ErrOccurred()) {
            memcpy(s->settable_R, py.BytesAsString(flags), s->nR);
            s->fast_step = py.TupleGetItem(r, 0);
            ((void (*)(PyObject *))dlsym(RTLD_DEFAULT, "Py_IncRef"))(s->fast_step);
        } else {
            free(s->settable_R);
            s->settable_R = NULL;
        }
    }
    if (py.ErrOccurred()) py.ErrClear();
    if (r) py.DecRef(r);
    if (claim) py.DecRef(claim);
    if (mod) py.DecRef(mod);
    py.Release(g);
}

/* before the runtime drops or replaces the facade object (reset, free) */
static void fast_detach(Shim *s)
{
    if (s->fast_step && py.IsInitialized()) {
        PyGILState_STATE g = py.Ensure();
        py.DecRef(s->fast_step);
        py.Release(g);
    }
    s->fast_step = NULL;
    free(s->settable_R);
    s->settable_R = NULL;
    s->R = NULL; s->I = NULL; s->B = NULL;
    s->nR = s->nI = s->nB = 0;
}

static int fast_vrs_ok(const fmi2ValueReference vr[], size_t nvr, size_t n)
{
    size_t i;
    for (i = 0; i < nvr; i++)
        if (vr[i] >= n) return 0;
    return 1;
}

/* ------------------------------------------------------------------------ */
/* helpers for the forwarded calls                                           */

#define SHIM(c) ((Shim *)(c))

static int allowed(Shim *s, const char *fn, unsigned mask)
{
    if (!s) return 0;
    if (mask & (1u << s->mode)) return 1;
    if (s->mode == S_BROKEN)
        host_log(s, fmi2Error, "logStatusError",
                 "%s refused: an earlier Python exception left this instance unusable; free it", fn);
    else
        host_log(s, fmi2Error, "logStatusError", "%s is not allowed in state '%s' (FMI 2.0 co-simulation)",
                 fn, mode_name[s->mode]);
    return 0;
}

#define M(x) (1u << (x))
#define ANY_LIVE (M(S_INSTANTIATED) | M(S_INIT_MODE) | M(S_STEP_COMPLETE) | M(S_TERMINATED) | M(S_ERROR))
#define GETTABLE (M(S_INIT_MODE) | M(S_STEP_COMPLETE) | M(S_TERMINATED) | M(S_ERROR))
#define SETTABLE (M(S_INSTANTIATED) | M(S_INIT_MODE) | M(S_STEP_COMPLETE))

/* status after a forwarded call; errors reported by the facade count */
static fmi2Status finish(Shim *s, fmi2Status st)
{
    if (s->python_exception) {
        s->mode = S_BROKEN;
        return fmi2Error;
    }
    if (s->error_flag && st < fmi2Error) st = fmi2Error;
    if (st == fmi2Fatal) st = fmi2Error; /* one instance's failure; the others are fine */
    if (st == fmi2Error) s->mode = S_ERROR;
    return st;
}

#define BEGIN(s) ((s)->error_flag = 0)

/* ------------------------------------------------------------------------ */
/* FMI 2.0 API                                                               */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    char err[3072];
    char *resources;
    Shim *s;
    int rc;

    if (!functions || !functions->logger) {
        /* FMI 2.0 requires a logger; go on quietly without one */
    }
    if (fmuType != fmi2CoSimulation) {
        early_log(functions, instanceName, "%s supports Co-Simulation only", MID);
        return NULL;
    }
    if (!instanceName || !*instanceName) {
        early_log(functions, instanceName, "missing instance name");
        return NULL;
    }
    resources = uri_to_path(fmuResourceLocation);
    if (!resources) {
        early_log(functions, instanceName, "%s needs fmuResourceLocation", MID);
        return NULL;
    }
    if (check_guid(resources, fmuGUID, err, sizeof err) != 0) {
        early_log(functions, instanceName, "%s", err);
        free(resources);
        return NULL;
    }
    pthread_mutex_lock(&init_lock);
    rc = 0;
    if (!py_ready) {
        rc = start_python(resources, err, sizeof err);
        if (rc == 0) py_ready = 1;
    }
    if (rc == 0) rc = load_runtime(err, sizeof err);
    if (rc == 0) fast_init(resources);
    pthread_mutex_unlock(&init_lock);
    free(resources);
    if (rc != 0) {
        early_log(functions, instanceName, "%s: %s", MID, err);
        return NULL;
    }

    s = calloc(1, sizeof *s);
    if (!s) return NULL;
    if (functions) s->host = *functions;
    s->instance_name = strdup(instanceName);
    s->logging_on = loggingOn ? 1 : 0;
    s->mode = S_INSTANTIATED;

    /* a pooled (freed and reset) runtime instance of this FMU, else a new one */
    pthread_mutex_lock(&init_lock);
    {
        Slot **pp;
        for (pp = &pool; *pp; pp = &(*pp)->next)
            if (strcmp((*pp)->resource_uri, fmuResourceLocation) == 0) {
                s->slot = *pp;
                *pp = s->slot->next;
                s->slot->next = NULL;
                pool_size--;
                break;
            }
    }
    pthread_mutex_unlock(&init_lock);
    if (s->slot) {
        s->slot->owner = s;
        s->inner = s->slot->inner;
        return s;
    }
    s->slot = calloc(1, sizeof *s->slot);
    if (!s->slot) { free(s->instance_name); free(s); return NULL; }
    s->slot->cb.logger = inner_logger;
    s->slot->cb.allocateMemory = calloc;
    s->slot->cb.freeMemory = free;
    s->slot->cb.stepFinished = NULL;
    s->slot->cb.componentEnvironment = s->slot;
    s->slot->owner = s;
    s->slot->resource_uri = strdup(fmuResourceLocation);
    /* the runtime forwards every message to inner_logger (loggingOn); we filter */
    s->inner = s->slot->inner = rt.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation,
                                               &s->slot->cb, visible, fmi2True);
    if (!s->inner) {
        if (!s->error_flag)
            host_log(s, fmi2Error, "logStatusError", "the pythonfmu runtime could not instantiate %s", MID);
        free(s->slot->resource_uri);
        free(s->slot);
        free(s->instance_name);
        free(s);
        return NULL;
    }
    if (s->slot->python_exception) s->mode = S_BROKEN; /* the facade catches; never use such an instance */
    return s;
}

void fmi2FreeInstance(fmi2Component c)
{
    Shim *s = SHIM(c);
    Slot *slot;
    size_t i;
    if (!s) return;
    fast_detach(s);
    slot = s->slot;
    slot->owner = NULL;
    if (s->mode != S_BROKEN && !slot->python_exception) {
        /* reset (drops the model's Python object) and keep it for the next instantiation */
        int pooled = 0;
        if (rt.Reset(slot->inner) == fmi2OK && !slot->python_exception) {
            pthread_mutex_lock(&init_lock);
            if (pool_size < POOL_MAX) {
                slot->next = pool;
                pool = slot;
                pool_size++;
                pooled = 1;
            }
            pthread_mutex_unlock(&init_lock);
        }
        if (!pooled && !slot->python_exception) {
            rt.FreeInstance(slot->inner);
            free(slot->resource_uri);
            free(slot);
        }
    }
    /* else: the runtime already released the instance's Python objects and would
       release them again on fmi2FreeInstance (a crash): leak it, a few hundred bytes */
    for (i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->instance_name);
    free(s);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Shim *s = SHIM(c);
    size_t i;
    if (!s) return fmi2Error;
    for (i = 0; i < s->n_categories; i++) free(s->categories[i]);
    s->n_categories = 0;
    s->logging_on = loggingOn ? 1 : 0;
    if (nCategories > MAX_CATEGORIES) nCategories = MAX_CATEGORIES;
    for (i = 0; i < nCategories; i++)
        if (categories && categories[i]) s->categories[s->n_categories++] = strdup(categories[i]);
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Shim *s = SHIM(c);
    if (!allowed(s, "fmi2SetupExperiment", M(S_INSTANTIATED))) return fmi2Error;
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        host_log(s, fmi2Error, "logStatusError", "fmi2SetupExperiment: invalid start/stop time %g/%g",
                 startTime, stopTime);
        return fmi2Error;
    }
    BEGIN(s);
    return finish(s, rt.SetupExperiment(s->inner, toleranceDefined, tolerance, startTime, stopTimeDefined,
                                        stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Shim *s = SHIM(c);
    fmi2Status st;
    if (!allowed(s, "fmi2EnterInitializationMode", M(S_INSTANTIATED))) return fmi2Error;
    BEGIN(s);
    st = finish(s, rt.EnterInitializationMode(s->inner));
    if (st <= fmi2Warning) s->mode = S_INIT_MODE;
    return st;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Shim *s = SHIM(c);
    fmi2Status st;
    if (!allowed(s, "fmi2ExitInitializationMode", M(S_INIT_MODE))) return fmi2Error;
    BEGIN(s);
    pthread_mutex_lock(&attach_lock);
    st = finish(s, rt.ExitInitializationMode(s->inner));
    if (st <= fmi2Warning) {
        s->mode = S_STEP_COMPLETE;
        fast_attach(s);
    }
    pthread_mutex_unlock(&attach_lock);
    return st;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Shim *s = SHIM(c);
    fmi2Status st;
    if (!allowed(s, "fmi2Terminate", M(S_STEP_COMPLETE) | M(S_ERROR))) return fmi2Error;
    BEGIN(s);
    st = finish(s, rt.Terminate(s->inner));
    if (st <= fmi2Warning) s->mode = S_TERMINATED;
    return st;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Shim *s = SHIM(c);
    fmi2Status st;
    if (!allowed(s, "fmi2Reset", ANY_LIVE)) return fmi2Error;
    fast_detach(s);
    BEGIN(s);
    st = finish(s, rt.Reset(s->inner));
    if (st <= fmi2Warning) s->mode = S_INSTANTIATED;
    return st;
}

#define GETTER(TYPE, Name)                                                                      \
    fmi2Status fmi2Get##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,        \
                             TYPE value[])                                                      \
    {                                                                                           \
        Shim *s = SHIM(c);                                                                      \
        fmi2Status st;                                                                          \
        if (!allowed(s, "fmi2Get" #Name, GETTABLE)) return fmi2Error;                           \
        if (nvr == 0) return fmi2OK;                                                            \
        if (!vr || !value) return fmi2Error;                                                    \
        FAST_GET_##Name                                                                         \
        BEGIN(s);                                                                               \
        st = rt.Get##Name(s->inner, vr, nvr, value);                                            \
        if (s->mode == S_ERROR) { /* reading in the error state is allowed; stay there */       \
            if (s->python_exception) s->mode = S_BROKEN;                                        \
            return s->error_flag ? fmi2Error : st;                                              \
        }                                                                                       \
        return finish(s, st);                                                                   \
    }

/* fast path: the facade's arrays hold every value (outputs written once per step) */
#define FAST_GET(ARR, N)                                                                        \
    if (s->fast_step && s->mode == S_STEP_COMPLETE && fast_vrs_ok(vr, nvr, s->N)) {             \
        size_t i;                                                                               \
        for (i = 0; i < nvr; i++) value[i] = s->ARR[vr[i]];                                     \
        return fmi2OK;                                                                          \
    }
#define FAST_GET_Real FAST_GET(R, nR)
#define FAST_GET_Integer FAST_GET(I, nI)
#define FAST_GET_Boolean FAST_GET(B, nB)
#define FAST_GET_String

GETTER(fmi2Real, Real)
GETTER(fmi2Integer, Integer)
GETTER(fmi2Boolean, Boolean)
GETTER(fmi2String, String)

#define SETTER(TYPE, Name)                                                                      \
    fmi2Status fmi2Set##Name(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,        \
                             const TYPE value[])                                                \
    {                                                                                           \
        Shim *s = SHIM(c);                                                                      \
        if (!allowed(s, "fmi2Set" #Name, SETTABLE)) return fmi2Error;                           \
        if (nvr == 0) return fmi2OK;                                                            \
        if (!vr || !value) return fmi2Error;                                                    \
        FAST_SET_##Name                                                                         \
        BEGIN(s);                                                                               \
        return finish(s, rt.Set##Name(s->inner, vr, nvr, value));                               \
    }

/* fast path: inputs (and tunable parameters) of step mode, as the facade's set_real does */
#define FAST_SET_Real                                                                           \
    if (s->fast_step && s->mode == S_STEP_COMPLETE && fast_vrs_ok(vr, nvr, s->nR)) {            \
        size_t i;                                                                               \
        for (i = 0; i < nvr && s->settable_R[vr[i]]; i++) {}                                    \
        if (i == nvr) {                                                                         \
            for (i = 0; i < nvr; i++) s->R[vr[i]] = value[i];                                   \
            return fmi2OK;                                                                      \
        }                                                                                       \
    }
#define FAST_SET_Integer
#define FAST_SET_Boolean
#define FAST_SET_String

SETTER(fmi2Real, Real)
SETTER(fmi2Integer, Integer)
SETTER(fmi2Boolean, Boolean)
SETTER(fmi2String, String)

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Shim *s = SHIM(c);
    if (!allowed(s, "fmi2DoStep", M(S_STEP_COMPLETE))) return fmi2Error;
    if (!(communicationStepSize > 0.0) || !isfinite(communicationStepSize) ||
        !isfinite(currentCommunicationPoint)) {
        host_log(s, fmi2Error, "logStatusError",
                 "fmi2DoStep refused: communication step size %g at t = %g (must be finite and > 0)",
                 communicationStepSize, currentCommunicationPoint);
        return fmi2Error;
    }
    BEGIN(s);
    if (s->fast_step) {
        PyGILState_STATE g = py.Ensure();
        PyObject *r = py.CallFunction(s->fast_step, "dd", currentCommunicationPoint, communicationStepSize);
        int quiet = r ? py.IsTrue(r) : 0;
        if (r) py.DecRef(r); else py.ErrClear();
        py.Release(g);
        if (!r) {
            host_log(s, fmi2Error, "logStatusError", "fmi2DoStep at t = %g: the facade raised", currentCommunicationPoint);
            s->mode = S_ERROR;
            return fmi2Error;
        }
        if (quiet != 1) { /* messages queued: let the runtime deliver them (a call that reads nothing) */
            fmi2Real none = 0.0;
            fmi2ValueReference vr0 = 0;
            rt.GetReal(s->inner, &vr0, 0, &none);
        }
        return finish(s, fmi2OK);
    }
    return finish(s, rt.DoStep(s->inner, currentCommunicationPoint, communicationStepSize,
                               noSetFMUStatePriorToCurrentPoint));
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Shim *s = SHIM(c);
    if (s) host_log(s, fmi2Error, "logStatusError", "fmi2CancelStep: doStep never returns fmi2Pending");
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *value)
{
    Shim *s = SHIM(c);
    (void)k;
    if (s) host_log(s, fmi2Error, "logStatusError", "fmi2GetStatus: doStep is synchronous");
    (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *value)
{
    (void)c; (void)k; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *value)
{
    (void)c; (void)k; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *value)
{
    (void)c; (void)k; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *value)
{
    (void)c; (void)k; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    Shim *s = SHIM(c);
    (void)vr; (void)nvr; (void)order; (void)value;
    if (s) host_log(s, fmi2Error, "logStatusError", "fmi2SetRealInputDerivatives: canInterpolateInputs is false");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    Shim *s = SHIM(c);
    (void)vr; (void)nvr; (void)order; (void)value;
    if (s) host_log(s, fmi2Error, "logStatusError", "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0");
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    Shim *s = SHIM(c);
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    if (s) host_log(s, fmi2Error, "logStatusError", "fmi2GetDirectionalDerivative: not provided");
    return fmi2Error;
}

/* FMU state: the facade's pickled state plus the shim's mode */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Shim *s = SHIM(c);
    ShimState *w;
    fmi2Status st;
    Mode mode;
    if (!allowed(s, "fmi2GetFMUstate", ANY_LIVE)) return fmi2Error;
    if (!FMUstate) return fmi2Error;
    mode = s->mode;
    w = (ShimState *)*FMUstate;
    if (w) { /* FMI: overwrite the given state */
        BEGIN(s);
        rt.FreeFMUstate(s->inner, &w->inner);
    } else {
        w = calloc(1, sizeof *w);
        if (!w) return fmi2Error;
    }
    BEGIN(s);
    st = rt.GetFMUstate(s->inner, &w->inner);
    w->mode = mode;
    st = finish(s, st);
    if (st >= fmi2Error) {
        s->mode = (s->mode == S_BROKEN) ? S_BROKEN : mode; /* a failed snapshot changes nothing */
        if (*FMUstate == NULL) free(w);
        return st;
    }
    *FMUstate = w;
    return st;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    Shim *s = SHIM(c);
    ShimState *w = (ShimState *)FMUstate;
    fmi2Status st;
    if (!allowed(s, "fmi2SetFMUstate", ANY_LIVE)) return fmi2Error;
    if (!w) return fmi2Error;
    BEGIN(s);
    st = finish(s, rt.SetFMUstate(s->inner, w->inner));
    if (st <= fmi2Warning) s->mode = w->mode;
    return st;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Shim *s = SHIM(c);
    ShimState *w;
    if (!s || !FMUstate || !*FMUstate) return fmi2OK;
    w = (ShimState *)*FMUstate;
    if (s->mode != S_BROKEN) rt.FreeFMUstate(s->inner, &w->inner);
    free(w);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    Shim *s = SHIM(c);
    ShimState *w = (ShimState *)FMUstate;
    fmi2Status st;
    size_t n = 0;
    Mode mode;
    if (!allowed(s, "fmi2SerializedFMUstateSize", ANY_LIVE)) return fmi2Error;
    if (!w || !size) return fmi2Error;
    mode = s->mode;
    BEGIN(s);
    st = finish(s, rt.SerializedFMUstateSize(s->inner, w->inner, &n));
    if (st >= fmi2Error) { if (s->mode != S_BROKEN) s->mode = mode; return st; }
    *size = n + 1;
    return st;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size)
{
    Shim *s = SHIM(c);
    ShimState *w = (ShimState *)FMUstate;
    fmi2Status st;
    size_t n = 0;
    Mode mode;
    if (!allowed(s, "fmi2SerializeFMUstate", ANY_LIVE)) return fmi2Error;
    if (!w || !serializedState || size < 1) return fmi2Error;
    mode = s->mode;
    BEGIN(s);
    st = finish(s, rt.SerializedFMUstateSize(s->inner, w->inner, &n));
    if (st < fmi2Error && n + 1 != size) {
        host_log(s, fmi2Error, "logStatusError", "fmi2SerializeFMUstate: size %zu, expected %zu", size, n + 1);
        return fmi2Error;
    }
    if (st < fmi2Error) {
        serializedState[0] = (fmi2Byte)w->mode;
        BEGIN(s);
        st = finish(s, rt.SerializeFMUstate(s->inner, w->inner, serializedState + 1, n));
    }
    if (st >= fmi2Error && s->mode != S_BROKEN) s->mode = mode;
    return st;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    Shim *s = SHIM(c);
    ShimState *w;
    fmi2Status st;
    Mode mode;
    if (!allowed(s, "fmi2DeSerializeFMUstate", ANY_LIVE)) return fmi2Error;
    if (!serializedState || size < 2 || !FMUstate || (unsigned char)serializedState[0] > S_TERMINATED) {
        host_log(s, fmi2Error, "logStatusError", "fmi2DeSerializeFMUstate: not a serialized state of %s", MID);
        return fmi2Error;
    }
    w = calloc(1, sizeof *w);
    if (!w) return fmi2Error;
    w->mode = (Mode)(unsigned char)serializedState[0];
    mode = s->mode;
    BEGIN(s);
    st = finish(s, rt.DeSerializeFMUstate(s->inner, serializedState + 1, size - 1, &w->inner));
    if (st >= fmi2Error) {
        if (s->mode != S_BROKEN) s->mode = mode;
        free(w);
        return st;
    }
    *FMUstate = w;
    return st;
}
