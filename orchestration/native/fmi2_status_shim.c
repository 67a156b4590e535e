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
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef INNER_LIBRARY
#error "compile with -DINNER_LIBRARY=\"<file name of the pythonfmu binary>\""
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

static void *inner_symbol(const char *name) {
    if (!inner_handle) {
        Dl_info info;
        char path[4096];
        if (!dladdr((void *)&inner_symbol, &info) || !info.dli_fname) return NULL;
        strncpy(path, info.dli_fname, sizeof(path) - 1);
        path[sizeof(path) - 1] = '\0';
        char *slash = strrchr(path, '/');
        size_t dir_len = slash ? (size_t)(slash - path + 1) : 0;
        if (dir_len + strlen(INNER_LIBRARY) + 1 > sizeof(path)) return NULL;
        strcpy(path + dir_len, INNER_LIBRARY);
        inner_handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (!inner_handle) return NULL;
    }
    return dlsym(inner_handle, name);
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
        if (functions && functions->logger)
            functions->logger(functions->componentEnvironment, instance_name, fmi2Fatal, "logStatusFatal",
                              "cannot load the model library " INNER_LIBRARY " next to this binary");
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
