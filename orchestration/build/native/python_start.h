/*
 * Starting Python in a host that has none, for the status shims of both FMI versions
 * (fmi2_status_shim.c, fmi3_status_shim.c include this file once, after defining
 * set_load_error and PYTHON_RECORD).
 *
 * pythonfmu's and pythonfmu3's binaries do not link libpython; they expect the importing
 * process to have Python.  ensure_python looks for Python in the process.  If there is none, it
 * reads the record PYTHON_RECORD that the build wrote into the FMU's resources (the libpython,
 * the interpreter's home and the site-packages of the Python that built the FMU), loads that
 * libpython with RTLD_GLOBAL so that the model library's Python symbols resolve, and starts the
 * interpreter with the site-packages on its path.  A process that already has Python is left
 * exactly as it is; so is one whose Python an FMU of either version started first.
 */
#ifndef CRANE_PYTHON_START_H
#define CRANE_PYTHON_START_H

#ifndef PYTHON_RECORD
#error "compile with -DPYTHON_RECORD=\"<file name, under resources/, of the build's Python record>\""
#endif

/* What the build recorded about its Python: "key=value" lines, '#' starts a comment line.
 * libpython: the shared library; home: its prefix (PYTHONHOME form, "prefix[:exec_prefix]");
 * path: a site-packages folder (one line each, in order). */
typedef struct {
    char libpython[4096];
    char home[4096];
    char path[8192];                   /* the path lines joined with ':' */
} PythonRecord;

static int read_record(const char *file, PythonRecord *r) {
    FILE *f = fopen(file, "r");
    char line[4200];
    memset(r, 0, sizeof(*r));
    if (!f) return 0;
    while (fgets(line, sizeof(line), f)) {
        line[strcspn(line, "\r\n")] = '\0';
        char *eq = strchr(line, '=');
        if (line[0] == '#' || !eq) continue;
        *eq = '\0';
        const char *value = eq + 1;
        if (strcmp(line, "libpython") == 0) {
            snprintf(r->libpython, sizeof(r->libpython), "%s", value);
        } else if (strcmp(line, "home") == 0) {
            snprintf(r->home, sizeof(r->home), "%s", value);
        } else if (strcmp(line, "path") == 0 && value[0]) {
            size_t used = strlen(r->path);
            snprintf(r->path + used, sizeof(r->path) - used, "%s%s", used ? ":" : "", value);
        }
    }
    fclose(f);
    return 1;
}

/* the current value of an environment variable, copied (NULL: unset), to put back later */
static char *saved_env(const char *name) {
    const char *value = getenv(name);
    return value ? strdup(value) : NULL;
}

static void restore_env(const char *name, char *value) {
    if (value) setenv(name, value, 1);
    else unsetenv(name);
    free(value);
}

/* Make sure the process has a Python for the model library; 0 (and load_error) if it cannot.
 * ``dir`` is the folder of this binary, with its final slash: the record is PYTHON_RECORD in
 * the FMU's resources/, two folders up. */
static int ensure_python(const char *dir) {
    /* The host runs Python (our fmpy master, libcosimpy, ecospy: the python executable or its
     * libpython exports the C API), or was given it with LD_PRELOAD: leave everything to it and
     * to pythonfmu, as without this library. */
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized")) return 1;

    char file[4096];
    PythonRecord record;
    if ((size_t)snprintf(file, sizeof(file), "%s../../resources/%s", dir, PYTHON_RECORD) >= sizeof(file)
        || !read_record(file, &record) || !record.libpython[0]) {
        set_load_error("this process has no Python, and %s names no Python library to load: run the "
                       "importer with a libpython in LD_PRELOAD and its site-packages in PYTHONPATH "
                       "(crane env prints them), or rebuild the FMU with a Python that has a shared "
                       "libpython", file);
        return 0;
    }
    /* RTLD_GLOBAL: the model library, loaded next with RTLD_LOCAL, resolves its Python symbols
     * from here (so do the model libraries of the other FMUs of the process, which then find
     * Py_IsInitialized above and leave the interpreter to this one).  Never unloaded. */
    void *python = dlopen(record.libpython, RTLD_NOW | RTLD_GLOBAL);
    if (!python) {
        set_load_error("this process has no Python, and the one this FMU was built with cannot be "
                       "loaded (%s): run the importer with a Python of the same minor version, with the "
                       "packages of resources/requirements.txt, its libpython in LD_PRELOAD and its "
                       "site-packages in PYTHONPATH (crane env prints them), or rebuild the FMU on this "
                       "machine", dlerror());
        return 0;
    }
    int (*is_initialized)(void) = (int (*)(void))dlsym(python, "Py_IsInitialized");
    void (*initialize)(int) = (void (*)(int))dlsym(python, "Py_InitializeEx");
    void *(*save_thread)(void) = (void *(*)(void))dlsym(python, "PyEval_SaveThread");
    if (!is_initialized || !initialize || !save_thread) {
        set_load_error("%s lacks the Python C API (Py_InitializeEx, PyEval_SaveThread)", record.libpython);
        return 0;
    }
    if (is_initialized()) return 1;

    /* The interpreter is started here rather than by pythonfmu, which would start it in a thread
     * of its own and finalize it when the state of the first FMU's binary is released, while
     * the other FMUs of the process may still use it (and numpy cannot be imported again after
     * a Py_Finalize).  This one is never finalized: it lives until the process exits.
     * Py_InitializeEx(0) installs no signal handlers, so Ctrl-C keeps stopping the host.
     *
     * Its paths come from the environment, read once while it starts, and restored right after:
     * - PYTHONHOME, unless the host set one: the build's prefix, so that the standard library
     *   is that of the recorded libpython (left to itself, an embedded interpreter derives its
     *   prefix from the first python3 on PATH: on Debian /usr/bin/python3, whose library
     *   /usr/lib/python3.11 belongs to another build);
     * - PYTHONPATH: the build's site-packages, APPENDED to any value the host has.  As a
     *   PYTHONPATH entry it comes before the base installation's and the user's site-packages,
     *   which the build's virtual environment does not see, so no other numpy shadows the one
     *   the FMU was built with; appended, the host's own entries (a deliberate override, or the
     *   lines of crane env) still come first.  No .pth file is processed, as for any PYTHONPATH
     *   entry: the FMUs need only plain packages.
     * Restoring them keeps the host's environment, and that of the processes it starts,
     * unchanged.  This runs once per process, in the first FMI call of the first FMU, before any
     * Python thread exists.  (Two FMUs of a process whose first calls ran at the same time could
     * both get here; the importers we know load and instantiate FMUs one after the other.) */
    char *old_home = saved_env("PYTHONHOME");
    char *old_path = saved_env("PYTHONPATH");
    if (record.home[0] && !(old_home && old_home[0])) setenv("PYTHONHOME", record.home, 1);
    if (record.path[0]) {
        if (old_path && old_path[0]) {
            size_t n = strlen(old_path) + 1 + strlen(record.path) + 1;
            char *joined = (char *)malloc(n);
            if (joined) {
                snprintf(joined, n, "%s:%s", old_path, record.path);
                setenv("PYTHONPATH", joined, 1);
                free(joined);
            }
        } else {
            setenv("PYTHONPATH", record.path, 1);
        }
    }
    initialize(0);
    restore_env("PYTHONHOME", old_home);
    restore_env("PYTHONPATH", old_path);
    if (!is_initialized()) {
        set_load_error("%s could not start the interpreter", record.libpython);
        return 0;
    }
    save_thread();      /* release the GIL: pythonfmu takes it with PyGILState_Ensure in every call */
    return 1;
}

#endif
