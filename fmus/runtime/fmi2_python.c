/*
 * FMI 2.0 Co-Simulation interface of the railrough FMUs: every fmi2 call is
 * handed to the Python object of the instance (railrough.fmus.runtime.bridge).
 *
 * The Python C API is resolved at run time (dlsym) from the stable ABI, so one
 * binary serves any CPython >= 3.10 and needs no Python headers:
 *  - in a Python host (fmpy, libcosimpy, dask workers) the symbols come from
 *    the host process and the host's interpreter runs the FMU;
 *  - in a host without Python the library recorded in resources/runtime.txt
 *    (libpython=...) is loaded and an interpreter started for the recorded
 *    executable (executable=...), so that its environment's packages are found.
 * The interpreter is never finalised and the library has no static
 * destructors: ending the process runs no code of this FMU.
 *
 * Values cross as buffers: the Python side reads and writes the host's arrays
 * through memoryviews (no Python object per value).  Messages of status
 * warning and above always reach the host's logger; ok-level (debug) messages
 * only with debug logging on (fmi2Instantiate's loggingOn, fmi2SetDebugLogging).
 */

#define _GNU_SOURCE /* RTLD_DEFAULT, strdup */
#include <dlfcn.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <wchar.h>

#include "fmi2Functions.h"

#define EXPORT __attribute__((visibility("default")))

/* ------------------------------------------------------------------ Python C API (stable ABI) */

typedef struct _object PyObject;
typedef ssize_t Py_ssize_t;
typedef int PyGILState_STATE;

#define PYBUF_READ 0x100
#define PYBUF_WRITE 0x200

static struct {
    int ready;
    int (*IsInitialized)(void);
    int (*IsFinalizing)(void);
    void (*InitializeEx)(int);
    void (*SetProgramName)(const wchar_t *);
    wchar_t *(*DecodeLocale)(const char *, size_t *);
    void *(*EvalSaveThread)(void);
    PyGILState_STATE (*GILStateEnsure)(void);
    void (*GILStateRelease)(PyGILState_STATE);
    PyObject *(*ImportModule)(const char *);
    PyObject *(*GetAttrString)(PyObject *, const char *);
    PyObject *(*CallMethod)(PyObject *, const char *, const char *, ...);
    PyObject *(*MemoryViewFromMemory)(char *, Py_ssize_t, int);
    long (*LongAsLong)(PyObject *);
    int (*BytesAsStringAndSize)(PyObject *, char **, Py_ssize_t *);
    PyObject *(*BytesFromStringAndSize)(const char *, Py_ssize_t);
    PyObject *(*TupleNew)(Py_ssize_t);
    int (*TupleSetItem)(PyObject *, Py_ssize_t, PyObject *);
    void (*DecRef)(PyObject *);
    PyObject *(*ErrOccurred)(void);
    void (*ErrFetch)(PyObject **, PyObject **, PyObject **);
    void (*ErrClear)(void);
    PyObject *(*ObjectStr)(PyObject *);
    const char *(*UnicodeAsUTF8AndSize)(PyObject *, Py_ssize_t *);
} py;

static void *find(void *lib, const char *name) {
    return lib ? dlsym(lib, name) : dlsym(RTLD_DEFAULT, name);
}

/* Resolves the API from ``lib`` (NULL: the symbols already in the process); 0 if one is missing. */
static int resolve_api(void *lib) {
#define NEED(field, name) if (!(*(void **)&py.field = find(lib, name))) return 0
    NEED(IsInitialized, "Py_IsInitialized");
    NEED(InitializeEx, "Py_InitializeEx");
    NEED(DecodeLocale, "Py_DecodeLocale");
    NEED(EvalSaveThread, "PyEval_SaveThread");
    NEED(GILStateEnsure, "PyGILState_Ensure");
    NEED(GILStateRelease, "PyGILState_Release");
    NEED(ImportModule, "PyImport_ImportModule");
    NEED(GetAttrString, "PyObject_GetAttrString");
    NEED(CallMethod, "PyObject_CallMethod");
    NEED(MemoryViewFromMemory, "PyMemoryView_FromMemory");
    NEED(LongAsLong, "PyLong_AsLong");
    NEED(BytesAsStringAndSize, "PyBytes_AsStringAndSize");
    NEED(BytesFromStringAndSize, "PyBytes_FromStringAndSize");
    NEED(TupleNew, "PyTuple_New");
    NEED(TupleSetItem, "PyTuple_SetItem");
    NEED(DecRef, "Py_DecRef");
    NEED(ErrOccurred, "PyErr_Occurred");
    NEED(ErrFetch, "PyErr_Fetch");
    NEED(ErrClear, "PyErr_Clear");
    NEED(ObjectStr, "PyObject_Str");
    NEED(UnicodeAsUTF8AndSize, "PyUnicode_AsUTF8AndSize");
#undef NEED
    /* optional: deprecated since 3.11, and the finalisation probe is public only since 3.13 */
    *(void **)&py.SetProgramName = find(lib, "Py_SetProgramName");
    *(void **)&py.IsFinalizing = find(lib, "Py_IsFinalizing");
    if (!py.IsFinalizing) *(void **)&py.IsFinalizing = find(lib, "_Py_IsFinalizing");
    return 1;
}

/* ------------------------------------------------------------------ instances */

typedef struct {
    char *name;
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment environment;
    PyObject *object;  /* the bridge's Instance */
    PyObject *strings; /* the values of the last fmi2GetString, kept until the next */
    const char **string_values;
    size_t string_count;
} Instance;

typedef struct {
    size_t size;
    char data[];
} State;

enum { MESSAGES_PENDING = 8 };

/* Passes text to the logger as its format string with every '%' doubled. */
static void log_text(fmi2CallbackLogger logger, fmi2ComponentEnvironment env, const char *name,
                     fmi2Status status, const char *category, const char *text) {
    if (!logger) return;
    size_t n = 0, percents = 0;
    for (const char *p = text; *p; p++, n++) percents += (*p == '%');
    char *escaped = malloc(n + percents + 1);
    if (!escaped) {
        logger(env, name, status, category, "(message lost: out of memory)");
        return;
    }
    char *q = escaped;
    for (const char *p = text; *p; p++) {
        *q++ = *p;
        if (*p == '%') *q++ = '%';
    }
    *q = '\0';
    logger(env, name, status, category, escaped);
    free(escaped);
}

/* The text of the pending Python exception (cleared), or a copy of ``fallback``; free() it. */
static char *exception_text(const char *fallback) {
    PyObject *type = NULL, *value = NULL, *trace = NULL;
    char *out = NULL;
    if (!py.ErrOccurred()) return strdup(fallback);
    py.ErrFetch(&type, &value, &trace);
    PyObject *text = value ? py.ObjectStr(value) : (type ? py.ObjectStr(type) : NULL);
    if (text) {
        Py_ssize_t size = 0;
        const char *utf8 = py.UnicodeAsUTF8AndSize(text, &size);
        if (utf8) out = strdup(utf8);
        py.DecRef(text);
    }
    if (type) py.DecRef(type);
    if (value) py.DecRef(value);
    if (trace) py.DecRef(trace);
    py.ErrClear();
    return out ? out : strdup(fallback);
}

/* Messages the Python side queued: records "status\x1fcategory\x1ftext" separated by \x1e. */
static void flush_messages(Instance *inst) {
    PyObject *data = py.CallMethod(inst->object, "take_messages", NULL);
    char *buffer = NULL;
    Py_ssize_t size = 0;
    if (!data || py.BytesAsStringAndSize(data, &buffer, &size) != 0) {
        char *text = exception_text("messages lost");
        log_text(inst->logger, inst->environment, inst->name, fmi2Error, "logStatusError", text);
        free(text);
        if (data) py.DecRef(data);
        return;
    }
    char *copy = malloc((size_t)size + 1);
    if (copy) {
        memcpy(copy, buffer, (size_t)size);
        copy[size] = '\0';
        for (char *record = copy; record && *record;) {
            char *next = strchr(record, '\x1e');
            if (next) *next++ = '\0';
            char *category = strchr(record, '\x1f');
            char *text = category ? strchr(category + 1, '\x1f') : NULL;
            if (category && text) {
                *category++ = '\0';
                *text++ = '\0';
                log_text(inst->logger, inst->environment, inst->name, (fmi2Status)atoi(record), category, text);
            }
            record = next;
        }
        free(copy);
    }
    py.DecRef(data);
}

/* The status of a bridge call's result (a Python int: status + MESSAGES_PENDING if messages wait). */
static fmi2Status finish(Instance *inst, PyObject *result, const char *call) {
    if (!result) {
        char *text = exception_text("failed");
        char *message = malloc(strlen(call) + strlen(text) + 3);
        if (message) {
            sprintf(message, "%s: %s", call, text);
            log_text(inst->logger, inst->environment, inst->name, fmi2Error, "logStatusError", message);
            free(message);
        }
        free(text);
        return fmi2Error;
    }
    long code = py.LongAsLong(result);
    py.DecRef(result);
    if (code == -1 && py.ErrOccurred()) return finish(inst, NULL, call);
    if (code & MESSAGES_PENDING) flush_messages(inst);
    code &= ~MESSAGES_PENDING;
    return (code >= fmi2OK && code <= fmi2Pending) ? (fmi2Status)code : fmi2Error;
}

/* An argument the call must have; logs its name and returns fmi2Error without it. */
static fmi2Status missing(Instance *inst, const char *call, const char *argument) {
    char message[256];
    snprintf(message, sizeof message, "%s: the argument %s is NULL", call, argument);
    log_text(inst->logger, inst->environment, inst->name, fmi2Error, "logStatusError", message);
    return fmi2Error;
}

#define BEGIN(call) \
    Instance *inst = (Instance *)c; \
    if (!inst || !inst->object) return fmi2Error; \
    PyGILState_STATE gil = py.GILStateEnsure(); \
    const char *call_name = call; \
    fmi2Status status;
#define END \
    py.GILStateRelease(gil); \
    return status;

static PyObject *view(const void *data, size_t bytes, int flags) {
    static char empty[1];
    return py.MemoryViewFromMemory(bytes ? (char *)data : empty, (Py_ssize_t)bytes, flags);
}

/* Calls method(view of vr, view of values) on the instance. */
static fmi2Status call_arrays(Instance *inst, const char *method, const char *call, const fmi2ValueReference vr[],
                              size_t nvr, void *values, size_t item, int writable) {
    PyObject *refs = view(vr, nvr * sizeof(fmi2ValueReference), PYBUF_READ);
    PyObject *vals = view(values, nvr * item, writable ? PYBUF_WRITE : PYBUF_READ);
    PyObject *result = (refs && vals) ? py.CallMethod(inst->object, method, "(OO)", refs, vals) : NULL;
    if (refs) py.DecRef(refs);
    if (vals) py.DecRef(vals);
    return finish(inst, result, call);
}

/* ------------------------------------------------------------------ start-up */

typedef struct {
    char bridge[512];
    char libpython[4096];
    char executable[4096];
} Runtime;

static int hexval(char ch) {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
}

/* The local path of a resource location URI (file:///a/b, file:/a/b, file://localhost/a/b), or NULL. */
static char *uri_to_path(const char *uri) {
    if (!uri) return NULL;
    const char *p = uri;
    if (strncmp(p, "file://localhost/", 17) == 0) p += 16;
    else if (strncmp(p, "file:///", 8) == 0) p += 7;
    else if (strncmp(p, "file:/", 6) == 0) p += 5;
    else if (strncmp(p, "file:", 5) == 0) return NULL;
    char *out = malloc(strlen(p) + 1), *q = out;
    if (!out) return NULL;
    for (; *p; p++) {
        if (*p == '%' && hexval(p[1]) >= 0 && hexval(p[2]) >= 0) {
            *q++ = (char)(hexval(p[1]) * 16 + hexval(p[2]));
            p += 2;
        } else {
            *q++ = *p;
        }
    }
    while (q > out + 1 && q[-1] == '/') q--;
    *q = '\0';
    return out;
}

/* Reads resources/runtime.txt: lines key=value (bridge, libpython, executable). */
static int read_runtime(const char *resources, Runtime *rt, char *why, size_t why_size) {
    char path[4200];
    snprintf(path, sizeof path, "%s/runtime.txt", resources);
    FILE *f = fopen(path, "r");
    memset(rt, 0, sizeof *rt);
    if (!f) {
        snprintf(why, why_size, "cannot read %s: the FMU's resources are incomplete", path);
        return 0;
    }
    char line[8192];
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        char *eq = strchr(line, '=');
        if (!eq) continue;
        *eq = '\0';
        const char *value = eq + 1;
        if (strcmp(line, "bridge") == 0) snprintf(rt->bridge, sizeof rt->bridge, "%s", value);
        else if (strcmp(line, "libpython") == 0) snprintf(rt->libpython, sizeof rt->libpython, "%s", value);
        else if (strcmp(line, "executable") == 0) snprintf(rt->executable, sizeof rt->executable, "%s", value);
    }
    fclose(f);
    if (!rt->bridge[0]) {
        snprintf(why, why_size, "%s names no bridge module", path);
        return 0;
    }
    return 1;
}

static int we_started_python = 0;
static pthread_mutex_t start_lock = PTHREAD_MUTEX_INITIALIZER;

static int start_python(const Runtime *rt, char *why, size_t why_size);

/* The Python API ready and an interpreter running; 0 with ``why`` set if not possible. */
static int ensure_python(const Runtime *rt, char *why, size_t why_size) {
    pthread_mutex_lock(&start_lock);
    int ok = py.ready || start_python(rt, why, why_size);
    pthread_mutex_unlock(&start_lock);
    return ok;
}

static int start_python(const Runtime *rt, char *why, size_t why_size) {
    if (!resolve_api(NULL)) {
        if (!rt->libpython[0]) {
            snprintf(why, why_size, "no Python in this process, and the Python the FMU was built with has no "
                     "shared library to load");
            return 0;
        }
        void *lib = dlopen(rt->libpython, RTLD_NOW | RTLD_GLOBAL);
        if (!lib) {
            snprintf(why, why_size, "no Python in this process, and %s cannot be loaded: %s", rt->libpython,
                     dlerror());
            return 0;
        }
        if (!resolve_api(lib)) {
            snprintf(why, why_size, "%s lacks a function of the Python C API this FMU uses", rt->libpython);
            return 0;
        }
    }
    if (!py.IsInitialized()) {
        if (py.SetProgramName && rt->executable[0]) {
            wchar_t *program = py.DecodeLocale(rt->executable, NULL);
            if (program) py.SetProgramName(program); /* kept: Python keeps the pointer */
        }
        py.InitializeEx(0);
        py.EvalSaveThread();
        we_started_python = 1;
    }
    py.ready = 1;
    return 1;
}

static void log_plain(const fmi2CallbackFunctions *functions, const char *name, const char *text) {
    if (functions && functions->logger)
        log_text(functions->logger, functions->componentEnvironment, name, fmi2Error, "logStatusError", text);
}

/* ------------------------------------------------------------------ FMI 2.0 functions */

EXPORT const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

EXPORT const char *fmi2GetVersion(void) { return fmi2Version; }

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                     fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn) {
    const char *name = instanceName ? instanceName : "";
    char why[8400] = "";
    Runtime rt;
    if (fmuType != fmi2CoSimulation) {
        log_plain(functions, name, "fmi2Instantiate: this FMU has a co-simulation interface only");
        return NULL;
    }
    char *resources = uri_to_path(fmuResourceLocation);
    if (!resources) {
        snprintf(why, sizeof why, "fmi2Instantiate: the resource location %s is not a local file URI",
                 fmuResourceLocation ? fmuResourceLocation : "(none)");
        log_plain(functions, name, why);
        return NULL;
    }
    if (!read_runtime(resources, &rt, why, sizeof why) || !ensure_python(&rt, why, sizeof why)) {
        char message[8500];
        snprintf(message, sizeof message, "fmi2Instantiate: %s", why);
        log_plain(functions, name, message);
        free(resources);
        return NULL;
    }
    Instance *inst = calloc(1, sizeof *inst);
    if (!inst) {
        free(resources);
        return NULL;
    }
    inst->name = strdup(name);
    inst->logger = functions ? functions->logger : NULL;
    inst->environment = functions ? functions->componentEnvironment : NULL;
    PyGILState_STATE gil = py.GILStateEnsure();
    /* The boot module (resources/<bridge>.py) is imported with the resources first on sys.path, which
       is then left as it was; the boot module finds this FMU's package itself. */
    PyObject *result = NULL, *module = py.ImportModule("sys");
    PyObject *path = module ? py.GetAttrString(module, "path") : NULL;
    if (module) py.DecRef(module);
    module = NULL;
    if (path) {
        PyObject *added = py.CallMethod(path, "insert", "(is)", 0, resources);
        if (added) {
            py.DecRef(added);
            module = py.ImportModule(rt.bridge);
            PyObject *error = NULL, *value = NULL, *trace = NULL;
            if (!module) py.ErrFetch(&error, &value, &trace); /* kept across the removal */
            PyObject *removed = py.CallMethod(path, "remove", "(s)", resources);
            if (removed) py.DecRef(removed);
            else py.ErrClear();
            if (!module && error) {
                PyObject *text = value ? py.ObjectStr(value) : py.ObjectStr(error);
                Py_ssize_t size = 0;
                const char *utf8 = text ? py.UnicodeAsUTF8AndSize(text, &size) : NULL;
                snprintf(why, sizeof why, "fmi2Instantiate: cannot load %s from %s: %s", rt.bridge, resources,
                         utf8 ? utf8 : "unknown error");
                if (text) py.DecRef(text);
                py.ErrClear();
            }
            if (error) py.DecRef(error);
            if (value) py.DecRef(value);
            if (trace) py.DecRef(trace);
        }
        py.DecRef(path);
    }
    int loaded = module != NULL;
    if (loaded) {
        result = py.CallMethod(module, "instantiate", "(sssiii)", name, fmuGUID ? fmuGUID : "", resources,
                               visible ? 1 : 0, loggingOn ? 1 : 0, we_started_python);
        py.DecRef(module);
    }
    if (!result) {
        if (loaded) {
            char *text = exception_text("fmi2Instantiate failed");
            snprintf(why, sizeof why, "fmi2Instantiate: %s", text);
            free(text);
        } else if (!why[0]) {
            snprintf(why, sizeof why, "fmi2Instantiate: cannot load %s from %s", rt.bridge, resources);
        }
        log_plain(functions, name, why);
        py.GILStateRelease(gil);
        free(inst->name);
        free(inst);
        free(resources);
        return NULL;
    }
    inst->object = result;
    PyObject *code = py.CallMethod(inst->object, "pending", NULL);
    if (finish(inst, code, "fmi2Instantiate") > fmi2Warning) {
        py.DecRef(inst->object);
        inst->object = NULL;
    }
    py.GILStateRelease(gil);
    free(resources);
    if (!inst->object) {
        free(inst->name);
        free(inst);
        return NULL;
    }
    return inst;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = (Instance *)c;
    if (!inst) return;
    /* an interpreter shut down, or shutting down, is not called: the instance's objects go with it */
    if (inst->object && py.IsInitialized() && !(py.IsFinalizing && py.IsFinalizing())) {
        PyGILState_STATE gil = py.GILStateEnsure();
        PyObject *r = py.CallMethod(inst->object, "free", NULL);
        if (r) py.DecRef(r);
        else py.ErrClear();
        py.DecRef(inst->object);
        if (inst->strings) py.DecRef(inst->strings);
        py.GILStateRelease(gil);
    }
    free(inst->string_values);
    free(inst->name);
    free(inst);
}

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                                      const fmi2String categories[]) {
    if (c && nCategories && !categories) return missing((Instance *)c, "fmi2SetDebugLogging", "categories");
    BEGIN("fmi2SetDebugLogging")
    PyObject *names = py.TupleNew((Py_ssize_t)nCategories);
    for (size_t i = 0; names && i < nCategories; i++) {
        const char *s = categories[i] ? categories[i] : "";
        py.TupleSetItem(names, (Py_ssize_t)i, py.BytesFromStringAndSize(s, (Py_ssize_t)strlen(s)));
    }
    PyObject *result = names ? py.CallMethod(inst->object, "set_debug_logging", "(iO)", loggingOn ? 1 : 0, names)
                             : NULL;
    if (names) py.DecRef(names);
    status = finish(inst, result, call_name);
    END
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                                      fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    BEGIN("fmi2SetupExperiment")
    status = finish(inst, py.CallMethod(inst->object, "setup_experiment", "(ididd)", toleranceDefined ? 1 : 0,
                                        tolerance, startTime, stopTimeDefined ? 1 : 0, stopTime), call_name);
    END
}

#define SIMPLE(function, method, call) \
    EXPORT fmi2Status function(fmi2Component c) { \
        BEGIN(call) \
        status = finish(inst, py.CallMethod(inst->object, method, NULL), call_name); \
        END \
    }

SIMPLE(fmi2EnterInitializationMode, "enter_initialization_mode", "fmi2EnterInitializationMode")
SIMPLE(fmi2ExitInitializationMode, "exit_initialization_mode", "fmi2ExitInitializationMode")
SIMPLE(fmi2Terminate, "terminate", "fmi2Terminate")
SIMPLE(fmi2Reset, "reset", "fmi2Reset")

#define ARRAYS(function, type, method, call, writable) \
    EXPORT fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, type value[]) { \
        if (c && nvr && (!vr || !value)) return missing((Instance *)c, call, vr ? "value" : "vr"); \
        BEGIN(call) \
        status = call_arrays(inst, method, call_name, vr, nvr, (void *)value, sizeof(type), writable); \
        END \
    }

ARRAYS(fmi2GetReal, fmi2Real, "get_real", "fmi2GetReal", 1)
ARRAYS(fmi2GetInteger, fmi2Integer, "get_integer", "fmi2GetInteger", 1)
ARRAYS(fmi2GetBoolean, fmi2Boolean, "get_boolean", "fmi2GetBoolean", 1)
ARRAYS(fmi2SetReal, const fmi2Real, "set_real", "fmi2SetReal", 0)
ARRAYS(fmi2SetInteger, const fmi2Integer, "set_integer", "fmi2SetInteger", 0)
ARRAYS(fmi2SetBoolean, const fmi2Boolean, "set_boolean", "fmi2SetBoolean", 0)

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    if (c && nvr && (!vr || !value)) return missing((Instance *)c, "fmi2GetString", vr ? "value" : "vr");
    BEGIN("fmi2GetString")
    PyObject *refs = view(vr, nvr * sizeof(fmi2ValueReference), PYBUF_READ);
    PyObject *result = refs ? py.CallMethod(inst->object, "get_string", "(O)", refs) : NULL;
    if (refs) py.DecRef(refs);
    status = finish(inst, result, call_name);
    if (status <= fmi2Warning) {
        /* the values: one bytes object, NUL-separated, kept until the next call */
        PyObject *data = py.GetAttrString(inst->object, "string_buffer");
        char *buffer = NULL;
        Py_ssize_t size = 0;
        if (data && py.BytesAsStringAndSize(data, &buffer, &size) == 0) {
            const char **values = realloc(inst->string_values, (nvr ? nvr : 1) * sizeof *values);
            if (values) {
                inst->string_values = values;
                const char *p = buffer;
                for (size_t i = 0; i < nvr; i++) {
                    values[i] = p;
                    value[i] = p;
                    p += strlen(p) + 1;
                }
                if (inst->strings) py.DecRef(inst->strings);
                inst->strings = data;
                data = NULL;
            } else {
                status = fmi2Error;
            }
        } else {
            status = finish(inst, NULL, call_name);
        }
        if (data) py.DecRef(data);
    }
    END
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                const fmi2String value[]) {
    if (c && nvr && (!vr || !value)) return missing((Instance *)c, "fmi2SetString", vr ? "value" : "vr");
    BEGIN("fmi2SetString")
    PyObject *refs = view(vr, nvr * sizeof(fmi2ValueReference), PYBUF_READ);
    PyObject *values = py.TupleNew((Py_ssize_t)nvr);
    for (size_t i = 0; values && i < nvr; i++) {
        const char *s = value[i] ? value[i] : "";
        py.TupleSetItem(values, (Py_ssize_t)i, py.BytesFromStringAndSize(s, (Py_ssize_t)strlen(s)));
    }
    PyObject *result = (refs && values) ? py.CallMethod(inst->object, "set_string", "(OO)", refs, values) : NULL;
    if (refs) py.DecRef(refs);
    if (values) py.DecRef(values);
    status = finish(inst, result, call_name);
    END
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                             fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    BEGIN("fmi2DoStep")
    status = finish(inst, py.CallMethod(inst->object, "do_step", "(ddi)", currentCommunicationPoint,
                                        communicationStepSize, noSetFMUStatePriorToCurrentPoint ? 1 : 0), call_name);
    END
}

/* FMU states are copies of the serialised state (bytes from the Python side): no Python object is kept. */
static State *state_from(const char *data, size_t size) {
    State *s = malloc(sizeof *s + (size ? size : 1));
    if (!s) return NULL;
    s->size = size;
    if (size) memcpy(s->data, data, size);
    return s;
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    if (c && !FMUstate) return missing((Instance *)c, "fmi2GetFMUstate", "FMUstate");
    BEGIN("fmi2GetFMUstate")
    status = finish(inst, py.CallMethod(inst->object, "get_state", NULL), call_name);
    if (status <= fmi2Warning) {
        PyObject *data = py.GetAttrString(inst->object, "state_buffer");
        char *buffer = NULL;
        Py_ssize_t size = 0;
        if (data && py.BytesAsStringAndSize(data, &buffer, &size) == 0) {
            State *s = state_from(buffer, (size_t)size);
            if (s) {
                if (*FMUstate) free(*FMUstate);
                *FMUstate = s;
            } else {
                status = fmi2Error;
            }
        } else {
            status = finish(inst, NULL, call_name);
        }
        if (data) py.DecRef(data);
    }
    END
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    BEGIN("fmi2SetFMUstate")
    State *s = (State *)FMUstate;
    if (!s) {
        log_text(inst->logger, inst->environment, inst->name, fmi2Error, "logStatusError",
                 "fmi2SetFMUstate: no state given");
        status = fmi2Error;
    } else {
        PyObject *data = view(s->data, s->size, PYBUF_READ);
        status = finish(inst, data ? py.CallMethod(inst->object, "set_state", "(O)", data) : NULL, call_name);
        if (data) py.DecRef(data);
    }
    END
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    (void)c;
    if (FMUstate && *FMUstate) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    (void)c;
    if (!FMUstate || !size) return fmi2Error;
    *size = ((State *)FMUstate)->size;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                        size_t size) {
    Instance *inst = (Instance *)c;
    State *s = (State *)FMUstate;
    if (!s || !serializedState) return fmi2Error;
    if (size < s->size) {
        if (inst) log_text(inst->logger, inst->environment, inst->name, fmi2Error, "logStatusError",
                           "fmi2SerializeFMUstate: the buffer is smaller than fmi2SerializedFMUstateSize");
        return fmi2Error;
    }
    memcpy(serializedState, s->data, s->size);
    return fmi2OK;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                          fmi2FMUstate *FMUstate) {
    (void)c;
    if (!FMUstate || (!serializedState && size)) return fmi2Error;
    State *s = state_from(serializedState, size);
    if (!s) return fmi2Error;
    if (*FMUstate) free(*FMUstate);
    *FMUstate = s;
    return fmi2OK;
}

static fmi2Status unsupported(fmi2Component c, const char *what) {
    Instance *inst = (Instance *)c;
    if (inst) {
        char message[256];
        snprintf(message, sizeof message, "%s: not supported by this FMU (see its model description)", what);
        log_text(inst->logger, inst->environment, inst->name, fmi2Error, "logStatusError", message);
    }
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                               size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                               const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown; (void)dvKnown; (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                              const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                               const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
    return unsupported(c, "fmi2CancelStep (fmi2DoStep always completes before it returns)");
}

EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStatus (fmi2DoStep never returns fmi2Pending)");
}

EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetRealStatus");
}

EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetIntegerStatus");
}

EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetBooleanStatus");
}

EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return unsupported(c, "fmi2GetStringStatus");
}
