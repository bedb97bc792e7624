/*
 * CVehicle: a vehicle over wheel passages, an FMI 2.0 Co-Simulation FMU in C
 * that cannot get or set its state.
 *
 * FMI time counts wheel passages; a communication step of h passages is a
 * block.  The outputs at communication point t are the values for the block
 * of passages [t, t + h).  Wheel w (1..W) has the longitudinal creepage
 *
 *     k = floor((t - (w - 1) * lag) / (cycle / 2) + PHASE_SLACK)
 *     creepage_long[w] = traction  if k is even,  braking  if k is odd,
 *
 * i.e. each cycle of `cycle` passages is one traction phase followed by one
 * braking phase of equal length, and wheel w lags wheel 1 by (w - 1) * lag
 * passages.  The other outputs are the constant parameters.  See README.md.
 *
 * Built with CVEHICLE_GRID_POINTS = N > 0, it also sends a creepage profile along the passage: at the
 * grid point x_i = (i - 1) L / N of the track's period L,
 *
 *     creepage_long_variation[w,i] = amplitude cos(2 pi harmonic (i - 1) / N + (w - 1) pi / 2),
 *
 * amplitude and harmonic the parameters schedule.profile_amplitude and schedule.profile_harmonic.
 *
 * Build settings (-D): CVEHICLE_WHEELS (number of wheels W, default 1), CVEHICLE_GRID_POINTS (N, default
 * 0: no profile) and CVEHICLE_GUID (the guid of the modelDescription.xml written by build.py).
 */

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"

#ifndef CVEHICLE_WHEELS
#define CVEHICLE_WHEELS 1
#endif
#ifndef CVEHICLE_GUID
#error "CVEHICLE_GUID must be the guid of modelDescription.xml (build.py defines it)"
#endif
#if CVEHICLE_WHEELS < 1 || CVEHICLE_WHEELS > 99
#error "CVEHICLE_WHEELS must be 1..99 (value references give each kind 100 numbers)"
#endif

#define NW CVEHICLE_WHEELS
#ifndef CVEHICLE_GRID_POINTS
#define CVEHICLE_GRID_POINTS 0
#endif
#if CVEHICLE_GRID_POINTS < 0 || CVEHICLE_GRID_POINTS > 100000
#error "CVEHICLE_GRID_POINTS must be 0..100000"
#endif
#define NG CVEHICLE_GRID_POINTS
#define PI 3.14159265358979323846

/* A time this close below a phase boundary, in half cycles, counts as on it. */
#define PHASE_SLACK 1e-9
/* Relative tolerance between the master's communication point and our time. */
#define TIME_TOLERANCE 1e-9

/* ---- variables ----------------------------------------------------------- */

/* Parameters: value reference = index + 1. */
enum { P_TRACTION, P_BRAKING, P_CYCLE, P_LAG, P_LAT, P_SPIN, P_SPEED, P_LOAD,
#if NG > 0
       P_AMPLITUDE, P_HARMONIC,
#endif
       N_PARAMETERS };

static const struct {
    const char *name;
    double start;
    int tunable;   /* 1: may be set between steps; 0: fixed after initialisation */
    int positive;  /* 1: must be > 0 */
} PARAMETER[N_PARAMETERS] = {
    [P_TRACTION] = {"schedule.traction_creepage", 0.002, 1, 0},
    [P_BRAKING] = {"schedule.braking_creepage", -0.001, 1, 0},
    [P_CYCLE] = {"schedule.cycle_passages", 20000.0, 0, 1},
    [P_LAG] = {"schedule.wheel_lag_passages", 5000.0, 0, 0},
    [P_LAT] = {"schedule.creepage_lat", 0.0, 1, 0},
    [P_SPIN] = {"schedule.spin_1_m", 0.0, 1, 0},
    [P_SPEED] = {"schedule.speed_m_s", 40.0, 1, 1},
    [P_LOAD] = {"schedule.static_load_N", 1e5, 1, 1},
#if NG > 0
    [P_AMPLITUDE] = {"schedule.profile_amplitude", 0.0, 1, 0},
    [P_HARMONIC] = {"schedule.profile_harmonic", 3.0, 0, 1},
#endif
};

/* Value references of the outputs; the output of wheel w is base + w. */
#define VR_CREEPAGE_LONG 100
#define VR_CREEPAGE_LAT 200
#define VR_SPIN 300
#define VR_SPEED 400
#define VR_STATIC_LOAD 500
/* The profile: creepage_long_variation[w,i] has the value reference VR_PROFILE + (w - 1) N + i. */
#define VR_PROFILE 1000000

/* ---- the instance --------------------------------------------------------- */

typedef enum {
    INSTANTIATED = 1 << 0,
    INITIALIZATION_MODE = 1 << 1,
    STEP_COMPLETE = 1 << 2,
    TERMINATED = 1 << 3,
    ERROR_STATE = 1 << 4  /* after a failed fmi2DoStep: only get, reset, free */
} Mode;

#define ANY_MODE (INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE | TERMINATED | ERROR_STATE)
#define READABLE (INITIALIZATION_MODE | STEP_COMPLETE | TERMINATED | ERROR_STATE)

typedef struct {
    char *name;
    fmi2CallbackFunctions cb;
    int log_calls;
    Mode mode;
    double time;  /* passages so far */
    double p[N_PARAMETERS];
} Instance;

static const char *mode_name(Mode m)
{
    switch (m) {
    case INSTANTIATED: return "Instantiated";
    case INITIALIZATION_MODE: return "Initialization Mode";
    case STEP_COMPLETE: return "Step Complete";
    case TERMINATED: return "Terminated";
    case ERROR_STATE: return "Error (after a failed fmi2DoStep)";
    }
    return "?";
}

/* ---- logging -------------------------------------------------------------- */

#if defined __GNUC__
__attribute__((format(printf, 4, 5)))
#endif
static void log_message(const Instance *s, fmi2Status status, const char *category, const char *format, ...)
{
    char text[512], message[2 * sizeof text];
    size_t i, j = 0;
    va_list args;

    if (s->cb.logger == NULL) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    /* The logger reads its message as a printf format: escape '%'. */
    for (i = 0; text[i] != '\0'; i++) {
        if (text[i] == '%') message[j++] = '%';
        message[j++] = text[i];
    }
    message[j] = '\0';
    s->cb.logger(s->cb.componentEnvironment, s->name, status, category, message);
}

/* The log categories of modelDescription.xml. */
static const char *const CATEGORY[] = {"logStatusError", "logStatusDiscard", "logCalls"};
#define N_CATEGORIES (sizeof CATEGORY / sizeof CATEGORY[0])

#define LOG_ERROR(s, ...) log_message(s, fmi2Error, "logStatusError", __VA_ARGS__)
#define LOG_DISCARD(s, ...) log_message(s, fmi2Discard, "logStatusDiscard", __VA_ARGS__)
#define LOG_CALL(s, ...) do { if ((s)->log_calls) log_message(s, fmi2OK, "logCalls", __VA_ARGS__); } while (0)

/* 1 if the instance is in one of `modes`; else logs why not and returns 0. */
static int allowed(const Instance *s, int modes, const char *function)
{
    if (s->mode & modes) return 1;
    LOG_ERROR(s, "%s must not be called in state %s", function, mode_name(s->mode));
    return 0;
}

#define BEGIN(function, modes) \
    Instance *s = (Instance *)c; \
    if (s == NULL || !allowed(s, (modes), function)) return fmi2Error

#define NEED(pointer, function) \
    do { if ((pointer) == NULL) { LOG_ERROR(s, "%s: argument %s is NULL", function, #pointer); \
                                  return fmi2Error; } } while (0)

/* ---- the model ------------------------------------------------------------ */

static void set_defaults(Instance *s)
{
    int i;
    for (i = 0; i < N_PARAMETERS; i++) s->p[i] = PARAMETER[i].start;
    s->time = 0.0;
}

/* Longitudinal creepage of wheel w (1..NW) in the block starting at s->time. */
static double creepage_long(const Instance *s, int w)
{
    double half_cycle = 0.5 * s->p[P_CYCLE];
    double k = floor((s->time - (w - 1) * s->p[P_LAG]) / half_cycle + PHASE_SLACK);
    return fmod(k, 2.0) == 0.0 ? s->p[P_TRACTION] : s->p[P_BRAKING];
}

/* The wheel (1..NW) of an output value reference of kind `base`, or 0. */
static int wheel_of(fmi2ValueReference vr, fmi2ValueReference base)
{
    return vr > base && vr <= base + NW ? (int)(vr - base) : 0;
}

/* The name of a Real variable, or NULL if no Real variable has this reference. */
static const char *real_name(fmi2ValueReference vr, char *buffer, size_t size)
{
    static const struct { fmi2ValueReference base; const char *kind; } OUTPUTS[] = {
        {VR_CREEPAGE_LONG, "creepage_long"}, {VR_CREEPAGE_LAT, "creepage_lat"},
        {VR_SPIN, "spin"}, {VR_STATIC_LOAD, "static_load_N"}};
    size_t i;

    if (vr >= 1 && vr <= N_PARAMETERS) return PARAMETER[vr - 1].name;
    if (vr == VR_SPEED) return "speed_m_s";
#if NG > 0
    if (vr > VR_PROFILE && vr <= VR_PROFILE + (fmi2ValueReference)NW * NG) {
        unsigned k = vr - VR_PROFILE - 1;
        snprintf(buffer, size, "creepage_long_variation[%u,%u]", k / NG + 1, k % NG + 1);
        return buffer;
    }
#endif
    for (i = 0; i < sizeof OUTPUTS / sizeof OUTPUTS[0]; i++) {
        int w = wheel_of(vr, OUTPUTS[i].base);
        if (w) {
            snprintf(buffer, size, "%s[%d]", OUTPUTS[i].kind, w);
            return buffer;
        }
    }
    return NULL;
}

/* The value of Real variable `vr` (which real_name knows). */
static double real_value(const Instance *s, fmi2ValueReference vr)
{
    int w;
    if (vr >= 1 && vr <= N_PARAMETERS) return s->p[vr - 1];
    if ((w = wheel_of(vr, VR_CREEPAGE_LONG)) != 0) return creepage_long(s, w);
    if (wheel_of(vr, VR_CREEPAGE_LAT)) return s->p[P_LAT];
    if (wheel_of(vr, VR_SPIN)) return s->p[P_SPIN];
    if (vr == VR_SPEED) return s->p[P_SPEED];
#if NG > 0
    if (vr > VR_PROFILE) {
        unsigned k = vr - VR_PROFILE - 1;
        return s->p[P_AMPLITUDE] * cos(2.0 * PI * s->p[P_HARMONIC] * (double)(k % NG) / NG + (double)(k / NG) * PI / 2);
    }
#endif
    return s->p[P_LOAD];  /* static_load_N[w] */
}

/* 1 if `value` may be given to Real variable `vr` now; else logs why not and returns 0. */
static int settable(const Instance *s, fmi2ValueReference vr, double value)
{
    char buffer[64];
    const char *name = real_name(vr, buffer, sizeof buffer);

    if (name == NULL) {
        LOG_ERROR(s, "fmi2SetReal: no Real variable has value reference %u", vr);
        return 0;
    }
    if (vr < 1 || vr > N_PARAMETERS) {
        LOG_ERROR(s, "fmi2SetReal: %s (value reference %u) is not a parameter and cannot be set", name, vr);
        return 0;
    }
    if (!PARAMETER[vr - 1].tunable && !(s->mode & (INSTANTIATED | INITIALIZATION_MODE))) {
        LOG_ERROR(s, "fmi2SetReal: %s (value reference %u) is a fixed parameter: it can only be set "
                  "before fmi2ExitInitializationMode", name, vr);
        return 0;
    }
    if (!isfinite(value) || (PARAMETER[vr - 1].positive && !(value > 0.0))) {
        LOG_ERROR(s, "fmi2SetReal: %s = %g is not allowed (must be %s)", name, value,
                  PARAMETER[vr - 1].positive ? "finite and > 0" : "finite");
        return 0;
    }
    return 1;
}

/* ---- FMI functions: common ------------------------------------------------ */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    size_t i, k;
    int calls = nCategories == 0;
    BEGIN("fmi2SetDebugLogging", ANY_MODE);
    if (nCategories > 0) NEED(categories, "fmi2SetDebugLogging");
    for (i = 0; i < nCategories; i++) {
        for (k = 0; k < N_CATEGORIES; k++) {
            if (categories[i] != NULL && strcmp(categories[i], CATEGORY[k]) == 0) break;
        }
        if (k == N_CATEGORIES) {
            LOG_ERROR(s, "fmi2SetDebugLogging: unknown log category \"%s\" (known: %s, %s, %s)",
                      categories[i] == NULL ? "(NULL)" : categories[i], CATEGORY[0], CATEGORY[1], CATEGORY[2]);
            return fmi2Error;
        }
        if (strcmp(CATEGORY[k], "logCalls") == 0) calls = 1;
    }
    /* Errors and discards are always logged; logCalls traces the calls that change the instance. */
    s->log_calls = loggingOn && calls;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Instance *s;
    Instance probe;  /* logs before the instance exists */

    (void)fmuResourceLocation;  /* this FMU has no resources */
    (void)visible;
    if (functions == NULL) return NULL;
    memset(&probe, 0, sizeof probe);
    probe.cb = *functions;
    probe.name = (char *)(instanceName != NULL ? instanceName : "(NULL)");
    if (instanceName == NULL || instanceName[0] == '\0') {
        LOG_ERROR(&probe, "fmi2Instantiate: the instance name must not be NULL or empty");
        return NULL;
    }
    if (functions->allocateMemory == NULL || functions->freeMemory == NULL) {
        LOG_ERROR(&probe, "fmi2Instantiate: the callbacks allocateMemory and freeMemory are required");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        LOG_ERROR(&probe, "fmi2Instantiate: this FMU supports Co-Simulation only, not Model Exchange");
        return NULL;
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, CVEHICLE_GUID) != 0) {
        LOG_ERROR(&probe, "fmi2Instantiate: guid %s does not match this binary's %s (%d wheels)",
                  fmuGUID == NULL ? "(NULL)" : fmuGUID, CVEHICLE_GUID, NW);
        return NULL;
    }
    s = functions->allocateMemory(1, sizeof *s);
    if (s != NULL) s->name = functions->allocateMemory(strlen(instanceName) + 1, 1);
    if (s == NULL || s->name == NULL) {
        LOG_ERROR(&probe, "fmi2Instantiate: out of memory");
        if (s != NULL) functions->freeMemory(s);
        return NULL;
    }
    strcpy(s->name, instanceName);
    s->cb = *functions;
    s->log_calls = loggingOn != fmi2False;
    s->mode = INSTANTIATED;
    set_defaults(s);
    LOG_CALL(s, "fmi2Instantiate: %d wheels", NW);
    return s;
}

void fmi2FreeInstance(fmi2Component c)
{
    Instance *s = (Instance *)c;
    if (s == NULL) return;
    LOG_CALL(s, "fmi2FreeInstance");
    s->cb.freeMemory(s->name);
    s->cb.freeMemory(s);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    BEGIN("fmi2SetupExperiment", INSTANTIATED);
    (void)toleranceDefined;  /* the outputs are exact: no tolerance applies */
    (void)tolerance;
    (void)stopTimeDefined;  /* nothing depends on the stop time */
    (void)stopTime;
    if (!isfinite(startTime)) {
        LOG_ERROR(s, "fmi2SetupExperiment: startTime = %g passages is not finite", startTime);
        return fmi2Error;
    }
    s->time = startTime;
    LOG_CALL(s, "fmi2SetupExperiment: start at %.17g passages", startTime);
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BEGIN("fmi2EnterInitializationMode", INSTANTIATED);
    s->mode = INITIALIZATION_MODE;
    LOG_CALL(s, "fmi2EnterInitializationMode");
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BEGIN("fmi2ExitInitializationMode", INITIALIZATION_MODE);
    s->mode = STEP_COMPLETE;
    LOG_CALL(s, "fmi2ExitInitializationMode");
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    BEGIN("fmi2Terminate", STEP_COMPLETE);
    s->mode = TERMINATED;
    LOG_CALL(s, "fmi2Terminate at %.17g passages", s->time);
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    BEGIN("fmi2Reset", ANY_MODE);
    set_defaults(s);
    s->mode = INSTANTIATED;
    LOG_CALL(s, "fmi2Reset");
    return fmi2OK;
}

/* ---- getting and setting values ------------------------------------------- */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    size_t i;
    char buffer[64];
    BEGIN("fmi2GetReal", READABLE);
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2GetReal");
    NEED(value, "fmi2GetReal");
    for (i = 0; i < nvr; i++) {
        if (real_name(vr[i], buffer, sizeof buffer) == NULL) {
            LOG_ERROR(s, "fmi2GetReal: no Real variable has value reference %u", vr[i]);
            return fmi2Error;
        }
        value[i] = real_value(s, vr[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    size_t i;
    BEGIN("fmi2SetReal", INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE);
    if (nvr == 0) return fmi2OK;
    NEED(vr, "fmi2SetReal");
    NEED(value, "fmi2SetReal");
    for (i = 0; i < nvr; i++) {  /* all or nothing */
        if (!settable(s, vr[i], value[i])) return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        s->p[vr[i] - 1] = value[i];
        LOG_CALL(s, "fmi2SetReal: %s = %.17g", PARAMETER[vr[i] - 1].name, value[i]);
    }
    return fmi2OK;
}

/* This FMU has Real variables only: any Integer, Boolean or String reference is unknown. */
static fmi2Status no_variables(fmi2Component c, const char *function, const char *type,
                               const fmi2ValueReference vr[], size_t nvr, int modes)
{
    BEGIN(function, modes);
    if (nvr == 0) return fmi2OK;
    NEED(vr, function);
    LOG_ERROR(s, "%s: no %s variable has value reference %u (this FMU has Real variables only)",
              function, type, vr[0]);
    return fmi2Error;
}

#define SETTABLE (INSTANTIATED | INITIALIZATION_MODE | STEP_COMPLETE)

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    (void)value;
    return no_variables(c, "fmi2GetInteger", "Integer", vr, nvr, READABLE);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    (void)value;
    return no_variables(c, "fmi2GetBoolean", "Boolean", vr, nvr, READABLE);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    (void)value;
    return no_variables(c, "fmi2GetString", "String", vr, nvr, READABLE);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    (void)value;
    return no_variables(c, "fmi2SetInteger", "Integer", vr, nvr, SETTABLE);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    (void)value;
    return no_variables(c, "fmi2SetBoolean", "Boolean", vr, nvr, SETTABLE);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    (void)value;
    return no_variables(c, "fmi2SetString", "String", vr, nvr, SETTABLE);
}

/* ---- what this FMU does not provide --------------------------------------- */

static fmi2Status no_state(fmi2Component c, const char *function)
{
    BEGIN(function, ANY_MODE);
    LOG_ERROR(s, "%s: this FMU cannot get or set its state (canGetAndSetFMUstate=\"false\", "
              "canSerializeFMUstate=\"false\")", function);
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return no_state(c, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    (void)FMUstate;
    return no_state(c, "fmi2SetFMUstate");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return no_state(c, "fmi2FreeFMUstate");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate;
    (void)size;
    return no_state(c, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    (void)FMUstate;
    (void)serializedState;
    (void)size;
    return no_state(c, "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    (void)serializedState;
    (void)size;
    (void)FMUstate;
    return no_state(c, "fmi2DeSerializeFMUstate");
}

static fmi2Status not_provided(fmi2Component c, const char *function, const char *why)
{
    BEGIN(function, ANY_MODE);
    LOG_ERROR(s, "%s is not provided: %s", function, why);
    return fmi2Error;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    return not_provided(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative=\"false\"");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    return not_provided(c, "fmi2SetRealInputDerivatives", "this FMU has no inputs (canInterpolateInputs=\"false\")");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr, (void)nvr, (void)order, (void)value;
    return not_provided(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder=\"0\"");
}

/* ---- stepping --------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    double t = currentCommunicationPoint, h = communicationStepSize;
    BEGIN("fmi2DoStep", STEP_COMPLETE);
    (void)noSetFMUStatePriorToCurrentPoint;  /* there is no state to set */
    if (!isfinite(h) || h <= 0.0) {
        LOG_ERROR(s, "fmi2DoStep: communicationStepSize = %g passages is %s; it must be > 0", h,
                  h < 0.0 ? "negative" : h == 0.0 ? "zero" : "not finite");
        s->mode = ERROR_STATE;
        return fmi2Error;
    }
    if (!(fabs(t - s->time) <= TIME_TOLERANCE * fmax(1.0, fabs(s->time)))) {
        LOG_ERROR(s, "fmi2DoStep: currentCommunicationPoint = %.17g passages but this FMU is at %.17g "
                  "(it cannot go back or skip passages: it cannot set its state)", t, s->time);
        s->mode = ERROR_STATE;
        return fmi2Error;
    }
    s->time = t + h;
    LOG_CALL(s, "fmi2DoStep: %.17g passages from %.17g", h, t);
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return not_provided(c, "fmi2CancelStep", "fmi2DoStep never returns fmi2Pending (canRunAsynchronuously=\"false\")");
}

/* The status kinds this FMU does not provide: it never runs a step asynchronously. */
static fmi2Status no_status(fmi2Component c, const char *function, fmi2StatusKind kind)
{
    static const char *KIND[] = {"fmi2DoStepStatus", "fmi2PendingStatus", "fmi2LastSuccessfulTime",
                                 "fmi2Terminated"};
    BEGIN(function, STEP_COMPLETE | TERMINATED | ERROR_STATE);
    LOG_DISCARD(s, "%s: status kind %s is not provided (fmi2DoStep never returns fmi2Pending)", function,
              (unsigned)kind < 4 ? KIND[kind] : "(unknown)");
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value)
{
    (void)value;
    return no_status(c, "fmi2GetStatus", kind);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value)
{
    if (kind != fmi2LastSuccessfulTime) return no_status(c, "fmi2GetRealStatus", kind);
    {
        BEGIN("fmi2GetRealStatus", STEP_COMPLETE | TERMINATED | ERROR_STATE);
        NEED(value, "fmi2GetRealStatus");
        *value = s->time;
    }
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Integer *value)
{
    (void)value;
    return no_status(c, "fmi2GetIntegerStatus", kind);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Boolean *value)
{
    if (kind != fmi2Terminated) return no_status(c, "fmi2GetBooleanStatus", kind);
    {
        BEGIN("fmi2GetBooleanStatus", STEP_COMPLETE | TERMINATED | ERROR_STATE);
        NEED(value, "fmi2GetBooleanStatus");
        *value = fmi2False;  /* the FMU never asks to end the simulation */
    }
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value)
{
    (void)value;
    return no_status(c, "fmi2GetStringStatus", kind);
}
