/*
 * pyfmu_start.c - start-up: the FMU's configuration, which interpreter, the bundled libpython.
 *
 * resources/pyfmu.cfg (written by servoaxis/fmubuild/pyfmu.py) names the FMU's private Python
 * package, its facade class and the interpreter the FMU carries (paths relative to resources/):
 *
 *   package=FaultManager_<hash>_pkg      facade=faultmanager_slave.FaultManagerSlave
 *   python=3.11   libpython=python/libpython3.11-<hash>.so
 *   stdlib=python/python311.zip   dynload=python/lib-dynload
 *
 * Which interpreter (decided once per process and copy of this library):
 *   1. the host's, if the process already runs one (fmpy, libcosimpy, a Jupyter kernel: any
 *      Python 3.10+; the facade and the core are pure Python);
 *   2. else a bundled libpython of this very build already loaded by another copy of this FMU
 *      (found by its soname, which carries a hash of its content): shared;
 *   3. else the bundled one, loaded RTLD_LOCAL | RTLD_DEEPBIND under its unique soname and started
 *      isolated: PYTHON* variables ignored, no user site, no site import, no bytecode written,
 *      no signal handlers, sys.path = the stdlib zip, lib-dynload, resources/ only. Its
 *      extension modules carry a DT_NEEDED on that soname (and RUNPATH $ORIGIN/..), and are
 *      opened RTLD_DEEPBIND: they bind to this libpython even if the host's global scope holds
 *      another one (a C host linked with its own libpython, another tool's Python FMU loaded
 *      RTLD_GLOBAL). Nothing of it enters the host's global scope.
 * The interpreter is never finalised: extension modules cannot be unloaded, and hosts that
 * unload FMUs at exit would otherwise run into freed objects.
 */
#define _GNU_SOURCE
#include <Python.h> /* PyConfig of the bundled version (checked at load); every call goes through dlsym */

#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pyfmu.h"

PyApi py;
char pyfmu_package[256];
char pyfmu_facade[256];

static int started = 0;
static pthread_mutex_t start_lock = PTHREAD_MUTEX_INITIALIZER;

char *pyfmu_uri_to_path(const char *uri)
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

char *pyfmu_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf;
    long n;
    if (!f) return NULL;
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        return NULL;
    }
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

char *pyfmu_cfg_value(const char *text, const char *key)
{
    size_t k = strlen(key);
    const char *p = text;
    while (p && *p) {
        const char *eol = strchr(p, '\n');
        size_t n = eol ? (size_t)(eol - p) : strlen(p);
        if (n > k && strncmp(p, key, k) == 0 && p[k] == '=') {
            char *v = malloc(n - k);
            if (!v) return NULL;
            memcpy(v, p + k + 1, n - k - 1);
            v[n - k - 1] = 0;
            if (n - k - 1 > 0 && v[n - k - 2] == '\r') v[n - k - 2] = 0;
            return v;
        }
        p = eol ? eol + 1 : NULL;
    }
    return NULL;
}

#define SYM(field, name) (*(void **)&py.field = dlsym(h, name), py.field != NULL)

static int resolve(void *h)
{
    return SYM(IsInitialized, "Py_IsInitialized") && SYM(GILState_Ensure, "PyGILState_Ensure") &&
           SYM(GILState_Release, "PyGILState_Release") && SYM(ImportModule, "PyImport_ImportModule") &&
           SYM(GetAttrString, "PyObject_GetAttrString") && SYM(CallObject, "PyObject_CallObject") &&
           SYM(CallFunction, "PyObject_CallFunction") && SYM(CallMethod, "PyObject_CallMethod") &&
           SYM(TupleGetItem, "PyTuple_GetItem") && SYM(TupleSize, "PyTuple_Size") &&
           SYM(LongAsLong, "PyLong_AsLong") && SYM(LongAsVoidPtr, "PyLong_AsVoidPtr") &&
           SYM(BytesFromStringAndSize, "PyBytes_FromStringAndSize") && SYM(BytesAsString, "PyBytes_AsString") &&
           SYM(BytesSize, "PyBytes_Size") && SYM(UnicodeAsUTF8AndSize, "PyUnicode_AsUTF8AndSize") &&
           SYM(UnicodeDecodeFSDefault, "PyUnicode_DecodeFSDefault") && SYM(SysGetObject, "PySys_GetObject") &&
           SYM(ListInsert, "PyList_Insert") && SYM(SequenceContains, "PySequence_Contains") &&
           SYM(ObjectStr, "PyObject_Str") && SYM(ErrOccurred, "PyErr_Occurred") && SYM(ErrFetch, "PyErr_Fetch") &&
           SYM(ErrClear, "PyErr_Clear") && SYM(IncRef, "Py_IncRef") && SYM(DecRef, "Py_DecRef");
}

/* "3.11.7 (main, ...)" -> 311 */
static int version_of(void *h)
{
    const char *(*get_version)(void);
    const char *v;
    int major = 0, minor = 0;
    *(void **)&get_version = dlsym(h, "Py_GetVersion");
    v = get_version ? get_version() : NULL;
    if (!v || sscanf(v, "%d.%d", &major, &minor) != 2) return 0;
    return major * 100 + minor;
}

#define CHECK(call)                                                                                  \
    do {                                                                                             \
        st = (call);                                                                                 \
        if (exception(st)) {                                                                         \
            snprintf(err, errlen, "starting the bundled Python: %s", st.err_msg ? st.err_msg : #call); \
            goto fail;                                                                               \
        }                                                                                            \
    } while (0)

/* the bundled interpreter, isolated; h: the loaded libpython */
static int start_bundled(void *h, const char *resources, const char *cfg, char *err, size_t errlen)
{
    PyStatus (*pre_init)(const PyPreConfig *);
    void (*pre_isolated)(PyPreConfig *);
    void (*cfg_isolated)(PyConfig *);
    PyStatus (*set_str)(PyConfig *, wchar_t **, const char *);
    PyStatus (*list_append)(PyWideStringList *, const wchar_t *);
    wchar_t *(*decode)(const char *, size_t *);
    void (*raw_free)(void *);
    PyStatus (*init_cfg)(const PyConfig *);
    void (*cfg_clear)(PyConfig *);
    int (*exception)(PyStatus);
    PyThreadState *(*save_thread)(void);
    PyPreConfig pre;
    PyConfig config;
    PyStatus st;
    char home[4096], path[4096];
    const char *keys[3] = {"stdlib", "dynload", NULL};
    int i, config_made = 0;

    *(void **)&pre_init = dlsym(h, "Py_PreInitialize");
    *(void **)&pre_isolated = dlsym(h, "PyPreConfig_InitIsolatedConfig");
    *(void **)&cfg_isolated = dlsym(h, "PyConfig_InitIsolatedConfig");
    *(void **)&set_str = dlsym(h, "PyConfig_SetBytesString");
    *(void **)&list_append = dlsym(h, "PyWideStringList_Append");
    *(void **)&decode = dlsym(h, "Py_DecodeLocale");
    *(void **)&raw_free = dlsym(h, "PyMem_RawFree");
    *(void **)&init_cfg = dlsym(h, "Py_InitializeFromConfig");
    *(void **)&cfg_clear = dlsym(h, "PyConfig_Clear");
    *(void **)&exception = dlsym(h, "PyStatus_Exception");
    *(void **)&save_thread = dlsym(h, "PyEval_SaveThread");
    if (!pre_init || !pre_isolated || !cfg_isolated || !set_str || !list_append || !decode || !raw_free ||
        !init_cfg || !cfg_clear || !exception || !save_thread) {
        snprintf(err, errlen, "the bundled libpython lacks its initialisation functions");
        return -1;
    }
    pre_isolated(&pre);
    pre.utf8_mode = 1; /* file names and the facade's texts: UTF-8 whatever the host's locale */
    CHECK(pre_init(&pre));
    cfg_isolated(&config);
    config_made = 1;
    config.site_import = 0;
    config.user_site_directory = 0;
    config.install_signal_handlers = 0;
    config.parse_argv = 0;
    config.pathconfig_warnings = 0;
    config.write_bytecode = 0; /* the FMU's folder may be read-only */
    config.buffered_stdio = 1;
    snprintf(home, sizeof home, "%s/python", resources);
    CHECK(set_str(&config, &config.home, home));
    CHECK(set_str(&config, &config.prefix, home));
    CHECK(set_str(&config, &config.exec_prefix, home));
    CHECK(set_str(&config, &config.base_prefix, home));
    CHECK(set_str(&config, &config.base_exec_prefix, home));
    CHECK(set_str(&config, &config.program_name, "python3"));
    snprintf(path, sizeof path, "%s/bin/python3", home); /* not there: sys.executable is a name only */
    CHECK(set_str(&config, &config.executable, path));
    config.module_search_paths_set = 1;
    for (i = 0; keys[i]; i++) {
        char *rel = pyfmu_cfg_value(cfg, keys[i]);
        wchar_t *w;
        if (!rel) {
            snprintf(err, errlen, "%s/pyfmu.cfg lacks %s=", resources, keys[i]);
            goto fail;
        }
        snprintf(path, sizeof path, "%s/%s", resources, rel);
        free(rel);
        w = decode(path, NULL);
        if (!w) {
            snprintf(err, errlen, "cannot decode the path %s", path);
            goto fail;
        }
        st = list_append(&config.module_search_paths, w);
        raw_free(w);
        if (exception(st)) {
            snprintf(err, errlen, "PyConfig: %s", st.err_msg ? st.err_msg : "?");
            goto fail;
        }
    }
    CHECK(init_cfg(&config));
    cfg_clear(&config);
    save_thread(); /* release the GIL: every call takes it (PyGILState_Ensure) */
    return 0;
fail:
    if (config_made) cfg_clear(&config);
    return -1;
}

static void *load_bundled(const char *resources, const char *cfg, char *err, size_t errlen)
{
    char path[4096];
    char *rel = pyfmu_cfg_value(cfg, "libpython");
    const char *base;
    void *h;
    if (!rel) {
        snprintf(err, errlen, "%s/pyfmu.cfg lacks libpython=", resources);
        return NULL;
    }
    snprintf(path, sizeof path, "%s/%s", resources, rel);
    free(rel);
    base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    /* another copy of this FMU (another extraction of the same build) may have started it */
    h = dlopen(base, RTLD_NOW | RTLD_LOCAL | RTLD_NOLOAD);
    if (!h) h = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND);
    if (!h) snprintf(err, errlen, "cannot load the FMU's Python library %s: %s", path, dlerror());
    return h;
}

/* sys.path gets resources/ (the private package lives there) */
static int add_resources(const char *resources, char *err, size_t errlen)
{
    int g = py.GILState_Ensure();
    PyObject *path = py.SysGetObject("path"); /* borrowed */
    PyObject *dir = py.UnicodeDecodeFSDefault(resources);
    int ok = path && dir;
    if (ok && py.SequenceContains(path, dir) == 0) ok = py.ListInsert(path, 0, dir) == 0;
    if (dir) py.DecRef(dir);
    if (!ok) {
        py.ErrClear();
        snprintf(err, errlen, "cannot put %s on sys.path", resources);
    }
    py.GILState_Release(g);
    return ok ? 0 : -1;
}

/* extension modules of the bundled stdlib: dlopen'ed RTLD_DEEPBIND (see the head of this file) */
static void deepbind_extensions(void)
{
    int g = py.GILState_Ensure();
    PyObject *sys = py.ImportModule("sys");
    PyObject *r = sys ? py.CallMethod(sys, "setdlopenflags", "i", RTLD_NOW | RTLD_LOCAL | RTLD_DEEPBIND) : NULL;
    if (r) py.DecRef(r);
    if (sys) py.DecRef(sys);
    py.ErrClear();
    py.GILState_Release(g);
}

int pyfmu_start(const char *resources, char *err, size_t errlen)
{
    char path[4096];
    char *cfg = NULL;
    int (*host_initialized)(void);
    int rc = -1;

    pthread_mutex_lock(&start_lock);
    snprintf(path, sizeof path, "%s/pyfmu.cfg", resources);
    cfg = pyfmu_read_file(path, NULL);
    if (!cfg) {
        snprintf(err, errlen, "cannot read %s: %s", path, strerror(errno));
        goto done;
    }
    if (!pyfmu_package[0]) {
        char *pkg = pyfmu_cfg_value(cfg, "package"), *facade = pyfmu_cfg_value(cfg, "facade");
        if (pkg && facade) {
            snprintf(pyfmu_package, sizeof pyfmu_package, "%s", pkg);
            snprintf(pyfmu_facade, sizeof pyfmu_facade, "%s", facade);
        }
        free(pkg);
        free(facade);
        if (!pyfmu_package[0]) {
            snprintf(err, errlen, "%s lacks package= or facade=", path);
            goto done;
        }
    }
    if (!started) {
        void *h;
        *(void **)&host_initialized = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
        if (host_initialized && host_initialized()) {
            h = RTLD_DEFAULT; /* 1. the host's interpreter */
            if (version_of(h) < 310) {
                snprintf(err, errlen, "the host's Python is %d.%d; %s needs 3.10 or later", version_of(h) / 100,
                         version_of(h) % 100, MID);
                goto done;
            }
            if (!resolve(h)) {
                snprintf(err, errlen, "the host's Python lacks functions of the stable ABI");
                goto done;
            }
        } else {
            int want = 0;
            char *ver = pyfmu_cfg_value(cfg, "python");
            if (ver) {
                int major = 0, minor = 0;
                if (sscanf(ver, "%d.%d", &major, &minor) == 2) want = major * 100 + minor;
                free(ver);
            }
            h = load_bundled(resources, cfg, err, errlen); /* 2. or 3. */
            if (!h) goto done;
            if (version_of(h) != want) {
                snprintf(err, errlen, "the FMU's Python library is %d.%d, its configuration says %d.%d",
                         version_of(h) / 100, version_of(h) % 100, want / 100, want % 100);
                goto done;
            }
            if (!resolve(h)) {
                snprintf(err, errlen, "the FMU's Python library lacks functions of the stable ABI");
                goto done;
            }
            if (!py.IsInitialized()) {
                if (start_bundled(h, resources, cfg, err, errlen) != 0) goto done;
                deepbind_extensions();
            }
        }
        started = 1;
    }
    if (add_resources(resources, err, errlen) != 0) goto done;
    rc = 0;
done:
    free(cfg);
    pthread_mutex_unlock(&start_lock);
    return rc;
}
