/*
 * pyfmu.h - the binary of a Python-backed FMU (FMI 2.0 Co-Simulation), shared declarations.
 *
 * The shim implements the whole FMI 2.0 CS API itself and calls one plain Python object per
 * instance (the facade, fmus/pyruntime/xmlslave.py) through a small set of CPython functions of
 * the STABLE ABI, resolved with dlsym: in a Python host those of the host's interpreter (any
 * 3.10+), elsewhere those of the interpreter the FMU carries (resources/python/), loaded with
 * RTLD_LOCAL | RTLD_DEEPBIND and started isolated.
 *
 *   pyfmu.h        this header: the instance, the Python function table, the modules' entry points
 *   pyfmu_start.c  start-up: configuration, which interpreter, loading and starting the bundled one
 *   pyfmu_fast.c   the per-step path: get/set as memory copies, doStep as one Python call
 *   pyfmu_api.c    the FMI 2.0 API: state machine (one mask per function), lifecycle, FMU state, logging
 *
 * No Python header is needed except by pyfmu_start.c (PyConfig of the bundled version): this
 * library has no undefined Python symbols and loads in any host.
 */
#ifndef PYFMU_H
#define PYFMU_H

#include <stddef.h>

#include "fmi2Functions.h"

#ifndef MODEL_IDENTIFIER
#error "compile with -DMODEL_IDENTIFIER=<modelIdentifier>"
#endif
#define PYFMU_STR2(x) #x
#define PYFMU_STR(x) PYFMU_STR2(x)
#define MID PYFMU_STR(MODEL_IDENTIFIER)

#define PYFMU_INTERNAL __attribute__((visibility("hidden")))

typedef struct _object PyObject; /* opaque: only pointers cross this boundary */

/* The CPython functions the shim calls (stable ABI, present in 3.10 ... 3.13). The GIL state is
   an enum in CPython: an int here. */
typedef struct {
    int (*IsInitialized)(void);
    int (*GILState_Ensure)(void);
    void (*GILState_Release)(int);
    PyObject *(*ImportModule)(const char *);
    PyObject *(*GetAttrString)(PyObject *, const char *);
    PyObject *(*CallObject)(PyObject *, PyObject *);
    PyObject *(*CallFunction)(PyObject *, const char *, ...);
    PyObject *(*CallMethod)(PyObject *, const char *, const char *, ...);
    PyObject *(*TupleGetItem)(PyObject *, ptrdiff_t);
    ptrdiff_t (*TupleSize)(PyObject *);
    long (*LongAsLong)(PyObject *);
    void *(*LongAsVoidPtr)(PyObject *);
    PyObject *(*BytesFromStringAndSize)(const char *, ptrdiff_t);
    char *(*BytesAsString)(PyObject *);
    ptrdiff_t (*BytesSize)(PyObject *);
    const char *(*UnicodeAsUTF8AndSize)(PyObject *, ptrdiff_t *);
    PyObject *(*UnicodeDecodeFSDefault)(const char *);
    PyObject *(*SysGetObject)(const char *);
    int (*ListInsert)(PyObject *, ptrdiff_t, PyObject *);
    int (*SequenceContains)(PyObject *, PyObject *);
    PyObject *(*ObjectStr)(PyObject *);
    PyObject *(*ErrOccurred)(void);
    void (*ErrFetch)(PyObject **, PyObject **, PyObject **);
    void (*ErrClear)(void);
    void (*IncRef)(PyObject *);
    void (*DecRef)(PyObject *);
} PyApi;

PYFMU_INTERNAL extern PyApi py;

typedef enum {
    S_INSTANTIATED = 0,
    S_INIT_MODE,
    S_STEP_COMPLETE,
    S_TERMINATED,
    S_ERROR,
    S_FATAL,
    N_MODES
} Mode;

#define MAX_CATEGORIES 32

/* status bit a facade call sets when it has queued log messages */
#define PYFMU_MESSAGES 0x10

typedef struct Shim {
    fmi2CallbackFunctions host;      /* copy of the host's callbacks */
    char *instance_name;
    Mode mode;
    int logging_on;
    size_t n_categories;             /* 0 = all categories */
    char *categories[MAX_CATEGORIES];
    PyObject *obj;                   /* the facade object */
    PyObject *step;                  /* its bound step() */
    PyObject *strings;               /* the last get_string result (keeps its UTF-8 alive) */
    /* the facade's value arrays (array.array memory), indexed by value reference */
    double *R; size_t nR;
    int *I; size_t nI;
    int *B; size_t nB;
    double *ctl;                     /* [t, h] of the step to come */
    /* per type: 1 = the shim may write this value reference itself in step mode (inputs) */
    unsigned char *inR, *inI, *inB;
} Shim;

/* pyfmu_start.c */
PYFMU_INTERNAL int pyfmu_start(const char *resources, char *err, size_t errlen);
PYFMU_INTERNAL char *pyfmu_uri_to_path(const char *uri);
PYFMU_INTERNAL char *pyfmu_read_file(const char *path, size_t *len);
PYFMU_INTERNAL char *pyfmu_cfg_value(const char *text, const char *key);
PYFMU_INTERNAL extern char pyfmu_package[256];   /* the FMU's private Python package */
PYFMU_INTERNAL extern char pyfmu_facade[256];    /* module.Class of the facade inside it */

/* pyfmu_api.c: the state machine (one mask of allowed modes per function, see MASKS there) */
typedef enum {
    F_SetDebugLogging, F_SetupExperiment, F_EnterInitializationMode, F_ExitInitializationMode,
    F_Terminate, F_Reset, F_Get, F_Set, F_DoStep, F_GetFMUstate, F_SetFMUstate, F_SerializeFMUstate,
    F_DeSerializeFMUstate, N_FUNCTIONS
} Function;
PYFMU_INTERNAL int pyfmu_allowed(Shim *s, Function f, const char *name);
PYFMU_INTERNAL void pyfmu_log(Shim *s, fmi2Status status, const char *category, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
PYFMU_INTERNAL fmi2Status pyfmu_result(Shim *s, PyObject *r, const char *fn);

/* pyfmu_fast.c */
PYFMU_INTERNAL int pyfmu_attach(Shim *s);
PYFMU_INTERNAL void pyfmu_detach(Shim *s);

#endif
