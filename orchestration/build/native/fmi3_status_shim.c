/*
 * FMI 3.0 co-simulation pass-through that reports a model's refusal as fmi3Error.
 *
 * pythonfmu3's binary answers fmi3OK after any Python call that returned, whatever the model
 * logged, and fmi3Fatal after a Python exception, having released the Python instance: any
 * further call on it crashes the host.  The project's slaves therefore never raise into
 * pythonfmu3: they refuse a bad parameter, input or state by logging the reason with status
 * fmi3Error and returning.  This library sits in front of the pythonfmu3 binary (loaded from the
 * same folder, file name INNER_LIBRARY), forwards every call, and returns fmi3Error from any call
 * on an instance during which that instance logged an fmi3Error.
 *
 * The host's instance handle is a Wrapper: the inner instance, the host's environment and
 * logger, and the flag "an error was logged during the current call".  The inner instance logs
 * through shim_logger with the Wrapper as its environment.  Only the hand-written functions are
 * here (loading, logging, the instantiation and freeing of an instance, entering initialization
 * mode with the start time, the independent variable's value in fmi3GetFloat64 and fmi3DoStep);
 * the build appends one
 * forwarding function per remaining FMI 3.0 function, generated from fmi3FunctionTypes.h
 * (orchestration/build/shim3.py), each of them
 *
 *     fmi3Status fmi3X(fmi3Instance instance, ...) -- begin_call, inner fmi3X, end_call.
 *
 * Like the FMI 2.0 shim, it makes the FMU start on its own in a host that has no Python (a C/C++
 * importer such as the ecos command-line tool): before it loads pythonfmu3's binary, which does
 * not link libpython, it starts the Python that the build recorded (python_start.h).
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

#ifndef INNER_LIBRARY
#error "compile with -DINNER_LIBRARY=\"<file name of the pythonfmu3 binary>\""
#endif
#ifndef PYTHON_RECORD
#error "compile with -DPYTHON_RECORD=\"<file name, under resources/, of the build's Python record>\""
#endif
#ifndef START_TIME_VR
#error "compile with -DSTART_TIME_VR=<value reference of the independent variable>"
#endif

typedef struct {
    fmi3Instance inner;
    fmi3InstanceEnvironment host_environment;
    fmi3LogMessageCallback host_logger;
    int error_logged;                  /* an fmi3Error was logged during the current call */
    fmi3Float64 now;                   /* the independent variable: the start time, then the last step's end */
} Wrapper;

static void *inner_handle = NULL;
static pthread_once_t inner_once = PTHREAD_ONCE_INIT;
static char load_error[2048] = "";     /* why the model library could not be loaded */

static void set_load_error(const char *format, ...) {
    va_list args;
    va_start(args, format);
    vsnprintf(load_error, sizeof(load_error), format, args);
    va_end(args);
}

#include "python_start.h"

/* the folder of this binary (binaries/x86_64-linux/ of the extracted FMU), with its final slash */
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

/* pythonfmu3's binary, like pythonfmu's, cannot be unloaded and frees its interpreter state
 * twice at process exit (its C++ globals first, then its __attribute__((destructor))), in freed
 * memory.  An exit handler registered once the binary is loaded runs before both: it releases
 * the state through the binary's own finalizePythonInterpreter, and the destructors find nothing
 * left to free (the FMI 2.0 shim's release_inner_state_at_exit says more). */
static void (*inner_finalize)(void) = NULL;

static void finalize_inner_at_exit(void) {
    if (inner_finalize) inner_finalize();
    inner_finalize = NULL;
}

static void load_inner(void) {
    char path[4096];
    if (!own_folder(path, sizeof(path))) {
        set_load_error("cannot locate this binary");
        return;
    }
    if (!ensure_python(path)) return;
    if (strlen(path) + strlen(INNER_LIBRARY) + 1 > sizeof(path)) {
        snprintf(load_error, sizeof(load_error), "the path of the model library is too long");
        return;
    }
    strcat(path, INNER_LIBRARY);
    inner_handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!inner_handle) {
        snprintf(load_error, sizeof(load_error), "%s", dlerror());
        return;
    }
    inner_finalize = (void (*)(void))dlsym(inner_handle, "finalizePythonInterpreter");
    if (inner_finalize && atexit(finalize_inner_at_exit) != 0) inner_finalize = NULL;
}

static void *inner_symbol(const char *name) {
    pthread_once(&inner_once, load_inner);
    return inner_handle ? dlsym(inner_handle, name) : NULL;
}

static void shim_logger(fmi3InstanceEnvironment environment, fmi3Status status, fmi3String category,
                        fmi3String message) {
    Wrapper *w = (Wrapper *)environment;
    if (!w) return;
    if (status == fmi3Error) w->error_logged = 1;
    if (w->host_logger) w->host_logger(w->host_environment, status, category, message);
}

static void begin_call(Wrapper *w) { w->error_logged = 0; }

/* the inner status, or fmi3Error where it said less and the model logged an error */
static fmi3Status end_call(Wrapper *w, fmi3Status status) {
    if (w->error_logged && status < fmi3Error) status = fmi3Error;
    w->error_logged = 0;
    return status;
}

static void log_to(fmi3InstanceEnvironment environment, fmi3LogMessageCallback logger, fmi3Status status,
                   const char *format, ...) {
    char message[2600];
    va_list args;
    if (!logger) return;
    va_start(args, format);
    vsnprintf(message, sizeof(message), format, args);
    va_end(args);
    logger(environment, status, "logStatusError", message);
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    fmi3InstantiateCoSimulationTYPE *instantiate =
        (fmi3InstantiateCoSimulationTYPE *)inner_symbol("fmi3InstantiateCoSimulation");
    if (!instantiate) {
        log_to(instanceEnvironment, logMessage, fmi3Fatal, "cannot load the model library %s: %s",
               INNER_LIBRARY, load_error[0] ? load_error : "fmi3InstantiateCoSimulation not found");
        return NULL;
    }
    Wrapper *w = (Wrapper *)calloc(1, sizeof(Wrapper));
    if (!w) return NULL;
    w->host_environment = instanceEnvironment;
    w->host_logger = logMessage;
    w->inner = instantiate(instanceName, instantiationToken, resourcePath, visible, loggingOn, eventModeUsed,
                           earlyReturnAllowed, requiredIntermediateVariables, nRequiredIntermediateVariables,
                           (fmi3InstanceEnvironment)w, shim_logger, intermediateUpdate);
    if (!w->inner) {
        free(w);
        return NULL;
    }
    return (fmi3Instance)w;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    log_to(instanceEnvironment, logMessage, fmi3Error, "%s: this FMU is a co-simulation FMU only", instanceName);
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instantiationToken; (void)resourcePath; (void)visible; (void)loggingOn;
    (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    log_to(instanceEnvironment, logMessage, fmi3Error, "%s: this FMU is a co-simulation FMU only", instanceName);
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    Wrapper *w = (Wrapper *)instance;
    fmi3FreeInstanceTYPE *free_instance = (fmi3FreeInstanceTYPE *)inner_symbol("fmi3FreeInstance");
    if (!w) return;
    if (free_instance && w->inner) free_instance(w->inner);
    free(w);
}

/* pythonfmu3 calls the slave's enter_initialization_mode without the experiment's start time:
 * it is handed over first as a fmi3SetFloat64 of the independent variable, which the slave takes
 * as the start time before initialization (cranefmi.fmi3.Fmi3Table.set_float64). */
fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    static fmi3EnterInitializationModeTYPE *inner = NULL;
    static fmi3SetFloat64TYPE *set_float64 = NULL;
    const fmi3ValueReference time_vr = START_TIME_VR;
    Wrapper *w = (Wrapper *)instance;
    if (!inner) inner = (fmi3EnterInitializationModeTYPE *)inner_symbol("fmi3EnterInitializationMode");
    if (!set_float64) set_float64 = (fmi3SetFloat64TYPE *)inner_symbol("fmi3SetFloat64");
    if (!w || !inner || !set_float64) return fmi3Error;
    begin_call(w);
    w->now = startTime;
    fmi3Status status = set_float64(w->inner, &time_vr, 1, &startTime, 1);
    if (status > fmi3Warning || w->error_logged) return end_call(w, status > fmi3Error ? status : fmi3Error);
    return end_call(w, inner(w->inner, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime));
}

/* A host may read the independent variable with the others (the ecos command-line tool logs every
 * variable in one call): the shim answers it with the instance's time, and asks the slave for
 * the rest.  A list without it goes to the slave as it is. */
fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
                          size_t nValueReferences, fmi3Float64 values[], size_t nValues) {
    static fmi3GetFloat64TYPE *inner = NULL;
    const fmi3ValueReference time_vr = START_TIME_VR;
    Wrapper *w = (Wrapper *)instance;
    size_t n_time = 0;
    if (!inner) inner = (fmi3GetFloat64TYPE *)inner_symbol("fmi3GetFloat64");
    if (!w || !inner) return fmi3Error;
    for (size_t i = 0; i < nValueReferences; i++) n_time += valueReferences[i] == time_vr;
    begin_call(w);
    if (n_time == 0 || nValues != nValueReferences)
        return end_call(w, inner(w->inner, valueReferences, nValueReferences, values, nValues));
    size_t n_rest = nValueReferences - n_time, k = 0;
    fmi3ValueReference *rest = (fmi3ValueReference *)malloc((n_rest ? n_rest : 1) * sizeof(*rest));
    fmi3Float64 *got = (fmi3Float64 *)malloc((n_rest ? n_rest : 1) * sizeof(*got));
    fmi3Status status = fmi3OK;
    if (!rest || !got) {
        free(rest);
        free(got);
        return end_call(w, fmi3Error);
    }
    for (size_t i = 0; i < nValueReferences; i++)
        if (valueReferences[i] != time_vr) rest[k++] = valueReferences[i];
    if (n_rest) status = inner(w->inner, rest, n_rest, got, n_rest);
    for (size_t i = 0, j = 0; i < nValueReferences; i++)
        values[i] = valueReferences[i] == time_vr ? w->now : got[j++];
    free(rest);
    free(got);
    return end_call(w, status);
}

/* fmi3DoStep, forwarded; a step that succeeded moves the instance's time to its end */
fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    static fmi3DoStepTYPE *inner = NULL;
    Wrapper *w = (Wrapper *)instance;
    if (!inner) inner = (fmi3DoStepTYPE *)inner_symbol("fmi3DoStep");
    if (!w || !inner) return fmi3Error;
    begin_call(w);
    fmi3Status status = end_call(w, inner(w->inner, currentCommunicationPoint, communicationStepSize,
                                          noSetFMUStatePriorToCurrentPoint, eventHandlingNeeded,
                                          terminateSimulation, earlyReturn, lastSuccessfulTime));
    if (status <= fmi3Warning) w->now = currentCommunicationPoint + communicationStepSize;
    return status;
}

/* the forwarding functions the build generates: FORWARD(name) begins them */
#define FORWARD_PROLOGUE(name)                                                      \
    static name##TYPE *inner = NULL;                                                \
    Wrapper *w = (Wrapper *)instance;                                               \
    if (!inner) inner = (name##TYPE *)inner_symbol(#name);                          \
    if (!w || !inner) return fmi3Error;                                             \
    begin_call(w)
