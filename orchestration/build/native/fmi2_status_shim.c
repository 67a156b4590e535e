/*
 * FMI 2.0 co-simulation pass-through that reports a model's refusal as fmi2Error.
 *
 * pythonfmu can only answer fmi2OK, fmi2Discard (do_step returned False) or fmi2Fatal (a
 * Python exception, after which it has released the Python instance: any further call on it
 * crashes the host).  The project's slaves therefore never raise into pythonfmu: they refuse
 * a bad parameter, input or state by logging the reason with status fmi2Error and returning.
 * This library sits in front of the pythonfmu binary (loaded from the same folder, file name
 * INNER_LIBRARY), forwards every call, and returns fmi2Error from any call during which the
 * model logged an fmi2Error.  It keeps the inner instance's logging on, so that errors reach
 * the importer whatever it asked for; OK-status (debug) messages are passed on only when the
 * importer enabled logging for their category.
 *
 * It also makes the FMU start on its own in a host that has no Python (a C/C++ importer such
 * as the ecos command-line tool).  pythonfmu's binary does not link libpython; it expects the
 * importing process to provide the interpreter.  Before loading INNER_LIBRARY, this library
 * looks for Python in the process.  If there is none, it reads the record PYTHON_RECORD that
 * the build wrote into the FMU's resources (the libpython, the interpreter's home and the
 * site-packages of the Python that built the FMU), loads that libpython with RTLD_GLOBAL so
 * that the model library's Python symbols resolve, and starts the interpreter with the
 * site-packages on its path.  A process that already has Python is left exactly as it is.
 * Where the Python came with the FMUs, it also keeps pythonfmu's binary from writing into freed
 * memory at process exit (see release_inner_state_at_exit).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef INNER_LIBRARY
#error "compile with -DINNER_LIBRARY=\"<file name of the pythonfmu binary>\""
#endif
#ifndef PYTHON_RECORD
#error "compile with -DPYTHON_RECORD=\"<file name, under resources/, of the build's Python record>\""
#endif

typedef struct {
    fmi2Component inner;
    fmi2CallbackFunctions callbacks;       /* handed to the inner instance */
    const fmi2CallbackFunctions *host;     /* the importer's callbacks */
    int error_logged;                      /* an fmi2Error was logged during the current call */
    int debug_logging;                     /* the importer's loggingOn / fmi2SetDebugLogging */
    size_t n_categories;                   /* 0: every category */
    char categories[16][64];
} Wrapper;

static int category_enabled(const Wrapper *w, const char *category) {
    if (!w->debug_logging) return 0;
    if (w->n_categories == 0) return 1;
    for (size_t i = 0; i < w->n_categories; i++)
        if (category && strcmp(w->categories[i], category) == 0) return 1;
    return 0;
}

static void *inner_handle = NULL;
static pthread_once_t inner_once = PTHREAD_ONCE_INIT;
static char load_error[2048] = "";     /* why the model library could not be loaded */

static void set_load_error(const char *format, ...) {
    va_list args;
    va_start(args, format);
    vsnprintf(load_error, sizeof(load_error), format, args);
    va_end(args);
}

/* the folder of this binary (binaries/linux64/ of the extracted FMU), with its final slash */
static int own_folder(char *dir, size_t size) {
    Dl_info info;
    if (!dladdr((void *)&own_folder, &info) || !info.dli_fname) return 0;
    const char *slash = strrchr(info.dli_fname, '/');
    size_t len = slash ? (size_t)(slash - info.dli_fname + 1) : 0;
    if (len + 1 > size) return 0;
    memcpy(dir, info.dli_fname, len);
    dir[len] = '\0';
    return 1;
}

#include "python_start.h"

/* pythonfmu's binary cannot be unloaded (it defines STB_GNU_UNIQUE symbols), so its state is
 * destroyed at process exit: first its C++ globals, among them the std::shared_ptr that owns
 * its interpreter state, then its __attribute__((destructor)), which resets that shared_ptr
 * again and so decrements a counter in freed memory.  That corrupts the heap, and a later
 * free() at exit can abort the importer ("free(): corrupted unsorted chunks", exit code 134).
 * Exit handlers run last-registered first, so a handler registered after the binary has been
 * loaded runs before its C++ globals are destroyed: it releases the state through pythonfmu's
 * own finalizePythonInterpreter, and the later destructors find nothing left to free.  (If the
 * importer unloads this library first, the handler runs then, with the same effect.)  This holds
 * in every host: in a Python process (fmpy, our master, pytest) the interpreter is finalized
 * before the C exit handlers run, and pythonfmu's destructor then read freed memory at exit
 * (valgrind: "Invalid read ... in finalizePythonInterpreter", a block freed by operator delete),
 * which aborted one process in a few with "corrupted double-linked list".  With the handler,
 * finalizePythonInterpreter runs once, while its state is still whole; for a host's own Python it
 * only releases pythonfmu's bookkeeping (it never finalizes an interpreter it did not start). */
static void (*inner_finalize)(void) = NULL;

static void finalize_inner_at_exit(void) {
    if (inner_finalize) inner_finalize();
    inner_finalize = NULL;
}

static void release_inner_state_at_exit(void) {
    inner_finalize = (void (*)(void))dlsym(inner_handle, "finalizePythonInterpreter");
    if (inner_finalize && atexit(finalize_inner_at_exit) != 0) inner_finalize = NULL;
}

static void load_inner(void) {
    char path[4096];
    if (!own_folder(path, sizeof(path))) {
        set_load_error("cannot locate this binary");
        return;
    }
    if (!ensure_python(path)) return;
    if (strlen(path) + strlen(INNER_LIBRARY) + 1 > sizeof(path)) {
        set_load_error("the path of the model library is too long");
        return;
    }
    strcat(path, INNER_LIBRARY);
    inner_handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!inner_handle) {
        set_load_error("%s", dlerror());
        return;
    }
    release_inner_state_at_exit();
}

static void *inner_symbol(const char *name) {
    pthread_once(&inner_once, load_inner);
    return inner_handle ? dlsym(inner_handle, name) : NULL;
}

/* unload the model library with this one, as an importer unloading a plain pythonfmu FMU would */
__attribute__((destructor)) static void unload_inner(void) {
    if (inner_handle) dlclose(inner_handle);
    inner_handle = NULL;
}

static void shim_logger(fmi2ComponentEnvironment env, fmi2String instance_name, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    Wrapper *w = (Wrapper *)env;
    char text[8192];
    va_list args;
    va_start(args, message);
    vsnprintf(text, sizeof(text), message ? message : "", args);
    va_end(args);
    if (status == fmi2Error) w->error_logged = 1;
    if (status == fmi2OK && !category_enabled(w, category)) return;
    if (w->host && w->host->logger)
        w->host->logger(w->host->componentEnvironment, instance_name, status, category, text);
}

static fmi2Status mapped(Wrapper *w, fmi2Status status) {
    if (w->error_logged && status < fmi2Error) status = fmi2Error;
    w->error_logged = 0;
    return status;
}

#define INNER(type, name) ((type)inner_symbol(#name))
#define W ((Wrapper *)c)

/* one forwarding function per FMI call that takes the component first and returns a status */
#define FORWARD(name, params, args)                                           \
    fmi2Status name params {                                                  \
        name##TYPE *f = INNER(name##TYPE *, name);                            \
        if (!c) return fmi2Error;                                             \
        if (!f) return fmi2Error;                                             \
        W->error_logged = 0;                                                  \
        return mapped(W, f args);                                             \
    }

const char *fmi2GetTypesPlatform(void) {
    fmi2GetTypesPlatformTYPE *f = INNER(fmi2GetTypesPlatformTYPE *, fmi2GetTypesPlatform);
    return f ? f() : fmi2TypesPlatform;
}

const char *fmi2GetVersion(void) {
    fmi2GetVersionTYPE *f = INNER(fmi2GetVersionTYPE *, fmi2GetVersion);
    return f ? f() : fmi2Version;
}

fmi2Component fmi2Instantiate(fmi2String instance_name, fmi2Type type, fmi2String guid,
                              fmi2String resource_location, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean logging_on) {
    fmi2InstantiateTYPE *f = INNER(fmi2InstantiateTYPE *, fmi2Instantiate);
    if (!f) {
        if (functions && functions->logger) {
            /* the logger takes a format: the reason goes in with its '%' doubled */
            char text[4200] = "cannot load the model library " INNER_LIBRARY " next to this binary: ";
            const char *reason = load_error[0] ? load_error : "it lacks fmi2Instantiate";
            size_t n = strlen(text);
            for (; *reason && n + 2 < sizeof(text); reason++) {
                if (*reason == '%') text[n++] = '%';
                text[n++] = *reason;
            }
            text[n] = '\0';
            functions->logger(functions->componentEnvironment, instance_name, fmi2Fatal, "logStatusFatal", text);
        }
        return NULL;
    }
    Wrapper *w = (Wrapper *)calloc(1, sizeof(Wrapper));
    if (!w) return NULL;
    w->host = functions;
    if (functions) w->callbacks = *functions;
    w->callbacks.logger = shim_logger;
    w->callbacks.componentEnvironment = w;
    w->debug_logging = logging_on ? 1 : 0;
    w->inner = f(instance_name, type, guid, resource_location, &w->callbacks, visible, fmi2True);
    if (!w->inner) {
        free(w);
        return NULL;
    }
    return w;
}

void fmi2FreeInstance(fmi2Component c) {
    fmi2FreeInstanceTYPE *f = INNER(fmi2FreeInstanceTYPE *, fmi2FreeInstance);
    if (!c) return;
    if (f) f(W->inner);
    free(W);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    /* the inner instance keeps logging everything; the filter is here */
    if (!c) return fmi2Error;
    W->debug_logging = on ? 1 : 0;
    W->n_categories = 0;
    for (size_t i = 0; i < n && i < 16; i++) {
        if (!cats || !cats[i]) continue;
        strncpy(W->categories[W->n_categories], cats[i], 63);
        W->categories[W->n_categories][63] = '\0';
        W->n_categories++;
    }
    return fmi2OK;
}
FORWARD(fmi2SetupExperiment, (fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                              fmi2Boolean stop_defined, fmi2Real stop),
        (W->inner, tol_defined, tol, start, stop_defined, stop))
FORWARD(fmi2EnterInitializationMode, (fmi2Component c), (W->inner))
FORWARD(fmi2ExitInitializationMode, (fmi2Component c), (W->inner))
FORWARD(fmi2Terminate, (fmi2Component c), (W->inner))
FORWARD(fmi2Reset, (fmi2Component c), (W->inner))
FORWARD(fmi2GetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]), (W->inner, vr, n, v))
FORWARD(fmi2GetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]), (W->inner, vr, n, v))
FORWARD(fmi2GetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]), (W->inner, vr, n, v))
FORWARD(fmi2GetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]), (W->inner, vr, n, v))
FORWARD(fmi2SetReal, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]), (W->inner, vr, n, v))
FORWARD(fmi2SetInteger, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]), (W->inner, vr, n, v))
FORWARD(fmi2SetBoolean, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]), (W->inner, vr, n, v))
FORWARD(fmi2SetString, (fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]), (W->inner, vr, n, v))
FORWARD(fmi2GetFMUstate, (fmi2Component c, fmi2FMUstate *s), (W->inner, s))
FORWARD(fmi2SetFMUstate, (fmi2Component c, fmi2FMUstate s), (W->inner, s))
FORWARD(fmi2FreeFMUstate, (fmi2Component c, fmi2FMUstate *s), (W->inner, s))
FORWARD(fmi2SerializedFMUstateSize, (fmi2Component c, fmi2FMUstate s, size_t *n), (W->inner, s, n))
FORWARD(fmi2SerializeFMUstate, (fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n), (W->inner, s, b, n))
FORWARD(fmi2DeSerializeFMUstate, (fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s), (W->inner, b, n, s))
FORWARD(fmi2GetDirectionalDerivative, (fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                       const fmi2ValueReference k[], size_t nk, const fmi2Real dk[], fmi2Real du[]),
        (W->inner, u, nu, k, nk, dk, du))
FORWARD(fmi2SetRealInputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      const fmi2Integer order[], const fmi2Real v[]),
        (W->inner, vr, n, order, v))
FORWARD(fmi2GetRealOutputDerivatives, (fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], fmi2Real v[]),
        (W->inner, vr, n, order, v))
FORWARD(fmi2DoStep, (fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior), (W->inner, t, h, no_prior))
FORWARD(fmi2CancelStep, (fmi2Component c), (W->inner))
FORWARD(fmi2GetStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Status *v), (W->inner, k, v))
FORWARD(fmi2GetRealStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Real *v), (W->inner, k, v))
FORWARD(fmi2GetIntegerStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Integer *v), (W->inner, k, v))
FORWARD(fmi2GetBooleanStatus, (fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v), (W->inner, k, v))
FORWARD(fmi2GetStringStatus, (fmi2Component c, const fmi2StatusKind k, fmi2String *v), (W->inner, k, v))
