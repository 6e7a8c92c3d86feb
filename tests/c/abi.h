/* The harness's view of the FMU's C API, for FMI 2.0 (default) or FMI 3.0
 * (-DFMI_VERSION=3): the functions are taken from the library through the
 * official function-pointer types of the standard's headers, and wrapped in
 * the few calls the cases need, so that one set of cases (harness.c) runs
 * through either ABI. The status codes of both standards are the same
 * numbers (ST_OK 0 .. Fatal 4). */
#ifndef HARNESS_ABI_H
#define HARNESS_ABI_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#ifdef _WIN32
#include <windows.h>
typedef HMODULE library;
static library lib_open(const char *path) { return LoadLibraryA(path); }
static void *lib_symbol(library lib, const char *name) {
    return (void *)(uintptr_t)GetProcAddress(lib, name);
}
static void lib_close(library lib) { FreeLibrary(lib); }
static const char *lib_error(void) { return "LoadLibrary failed"; }
#else
#include <dlfcn.h>
typedef void *library;
static library lib_open(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *lib_symbol(library lib, const char *name) { return dlsym(lib, name); }
static void lib_close(library lib) { dlclose(lib); }
static const char *lib_error(void) { return dlerror(); }
#endif

#ifndef FMI_VERSION
#define FMI_VERSION 2
#endif

/* (Not OK, ERROR, ...: windows.h defines some of those names.) */
enum { ST_OK = 0, ST_WARNING = 1, ST_DISCARD = 2, ST_ERROR = 3, ST_FATAL = 4 };

static const char *status_name(int s) {
    static const char *names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    return (unsigned)s < 6 ? names[s] : "?";
}

static void print_log(const char *name, int status, const char *category, const char *text) {
    printf("  log %s %s [%s]: %s\n", name ? name : "(null)", status_name(status),
           category ? category : "(null)", text);
}

typedef void *instance;
typedef unsigned int vr_t;

#define LOAD(prefix, name)                                                 \
    prefix##name = (prefix##name##TYPE *)lib_symbol(lib, #prefix #name);   \
    if (!prefix##name) {                                                   \
        fprintf(stderr, "missing symbol " #prefix #name "\n");             \
        missing = 1;                                                       \
    }

#if FMI_VERSION == 2
#include "fmi2FunctionTypes.h"

#define FUNCTIONS(X) \
    X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) X(FreeInstance) \
    X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate) X(Reset) \
    X(GetReal) X(GetInteger) X(GetBoolean) X(GetString) X(SetReal) X(SetInteger) X(SetBoolean) \
    X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate) X(SerializedFMUstateSize) \
    X(SerializeFMUstate) X(DeSerializeFMUstate) X(GetDirectionalDerivative) \
    X(SetRealInputDerivatives) X(GetRealOutputDerivatives) X(DoStep) X(CancelStep) X(GetStatus) \
    X(GetRealStatus) X(GetIntegerStatus) X(GetBooleanStatus) X(GetStringStatus) \
    X(EnterEventMode) X(NewDiscreteStates) X(EnterContinuousTimeMode) X(CompletedIntegratorStep) \
    X(SetTime) X(SetContinuousStates) X(GetDerivatives) X(GetEventIndicators) \
    X(GetContinuousStates) X(GetNominalsOfContinuousStates)

#define DECLARE(name) static fmi2##name##TYPE *fmi2##name;
FUNCTIONS(DECLARE)
#define LOAD2(name) LOAD(fmi2, name)
static int abi_load(library lib) {
    int missing = 0;
    FUNCTIONS(LOAD2)
    return missing;
}

/* The real variadic logger of FMI 2.0. */
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char text[2048];
    va_list args;
    (void)env;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    print_log(name, (int)status, category, text);
}
static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static const char *abi_version(void) { return fmi2GetVersion(); }
static instance abi_instantiate(const char *name, const char *token) {
    return fmi2Instantiate(name, fmi2CoSimulation, token, "", &callbacks, fmi2False, fmi2False);
}
/* Another interface type than co-simulation. */
static instance abi_instantiate_other_type(const char *name, const char *token) {
    return fmi2Instantiate(name, fmi2ModelExchange, token, "", &callbacks, fmi2False, fmi2False);
}
static int abi_enter_initialization(instance c, int tolerance_defined, double tolerance) {
    int s = fmi2SetupExperiment(c, tolerance_defined, tolerance, 0.0, fmi2False, 0.0);
    if (s > ST_WARNING) return s;
    int e = fmi2EnterInitializationMode(c);
    return e > s ? e : s;
}
static int abi_exit_initialization(instance c) { return fmi2ExitInitializationMode(c); }
static int abi_set_reals(instance c, const vr_t *vr, size_t n, const double *x) {
    return fmi2SetReal(c, vr, n, x);
}
static int abi_get_reals(instance c, const vr_t *vr, size_t n, double *x) {
    return fmi2GetReal(c, vr, n, x);
}
static int abi_set_enumeration(instance c, vr_t vr, int x) {
    const fmi2Integer v = x;
    return fmi2SetInteger(c, &vr, 1, &v);
}
static int abi_set_boolean(instance c, vr_t vr, int x) {
    const fmi2Boolean v = x ? fmi2True : fmi2False;
    return fmi2SetBoolean(c, &vr, 1, &v);
}
static int abi_get_string(instance c, vr_t vr) {
    fmi2String s = NULL;
    return fmi2GetString(c, &vr, 1, &s);
}
static int abi_do_step(instance c, double t, double h) { return fmi2DoStep(c, t, h, fmi2True); }
static int abi_directional(instance c, vr_t unknown, vr_t known, double seed, double *out) {
    return fmi2GetDirectionalDerivative(c, &unknown, 1, &known, 1, &seed, out);
}
static int abi_output_derivative(instance c, vr_t vr, double *out) {
    const fmi2Integer order = 1;
    return fmi2GetRealOutputDerivatives(c, &vr, 1, &order, out);
}
static int abi_terminate(instance c) { return fmi2Terminate(c); }
static int abi_reset(instance c) { return fmi2Reset(c); }
static void abi_free(instance c) { fmi2FreeInstance(c); }
static int abi_get_state(instance c, void **s) { return fmi2GetFMUstate(c, s); }
static int abi_set_state(instance c, void *s) { return fmi2SetFMUstate(c, s); }
static int abi_free_state(instance c, void **s) { return fmi2FreeFMUstate(c, s); }
static int abi_serialized_size(instance c, void *s, size_t *n) {
    return fmi2SerializedFMUstateSize(c, s, n);
}
static int abi_serialize(instance c, void *s, unsigned char *b, size_t n) {
    return fmi2SerializeFMUstate(c, s, (fmi2Byte *)b, n);
}
static int abi_deserialize(instance c, const unsigned char *b, size_t n, void **s) {
    return fmi2DeSerializeFMUstate(c, (const fmi2Byte *)b, n, s);
}

#else
#include "fmi3FunctionTypes.h"

#define FUNCTIONS(X) \
    X(GetVersion) X(SetDebugLogging) X(InstantiateModelExchange) X(InstantiateCoSimulation) \
    X(InstantiateScheduledExecution) X(FreeInstance) X(EnterInitializationMode) \
    X(ExitInitializationMode) X(EnterEventMode) X(Terminate) X(Reset) X(GetFloat32) X(GetFloat64) \
    X(GetInt8) X(GetUInt8) X(GetInt16) X(GetUInt16) X(GetInt32) X(GetUInt32) X(GetInt64) \
    X(GetUInt64) X(GetBoolean) X(GetString) X(GetBinary) X(GetClock) X(SetFloat32) X(SetFloat64) \
    X(SetInt8) X(SetUInt8) X(SetInt16) X(SetUInt16) X(SetInt32) X(SetUInt32) X(SetInt64) \
    X(SetUInt64) X(SetBoolean) X(SetString) X(SetBinary) X(SetClock) \
    X(GetNumberOfVariableDependencies) X(GetVariableDependencies) X(GetFMUState) X(SetFMUState) \
    X(FreeFMUState) X(SerializedFMUStateSize) X(SerializeFMUState) X(DeserializeFMUState) \
    X(GetDirectionalDerivative) X(GetAdjointDerivative) X(EnterConfigurationMode) \
    X(ExitConfigurationMode) X(GetIntervalDecimal) X(GetIntervalFraction) X(GetShiftDecimal) \
    X(GetShiftFraction) X(SetIntervalDecimal) X(SetIntervalFraction) X(SetShiftDecimal) \
    X(SetShiftFraction) X(EvaluateDiscreteStates) X(UpdateDiscreteStates) \
    X(EnterContinuousTimeMode) X(CompletedIntegratorStep) X(SetTime) X(SetContinuousStates) \
    X(GetContinuousStateDerivatives) X(GetEventIndicators) X(GetContinuousStates) \
    X(GetNominalsOfContinuousStates) X(GetNumberOfEventIndicators) \
    X(GetNumberOfContinuousStates) X(EnterStepMode) X(GetOutputDerivatives) X(DoStep) \
    X(ActivateModelPartition)

#define DECLARE(name) static fmi3##name##TYPE *fmi3##name;
FUNCTIONS(DECLARE)
#define LOAD3(name) LOAD(fmi3, name)
static int abi_load(library lib) {
    int missing = 0;
    FUNCTIONS(LOAD3)
    return missing;
}

/* FMI 3.0's logger; the instance environment is the instance's name. */
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    print_log((const char *)env, (int)status, category, message);
}

static const char *abi_version(void) { return fmi3GetVersion(); }
static instance abi_instantiate(const char *name, const char *token) {
    return fmi3InstantiateCoSimulation(name, token, NULL, fmi3False, fmi3False, fmi3False,
                                       fmi3False, NULL, 0, (void *)name, logger, NULL);
}
static instance abi_instantiate_other_type(const char *name, const char *token) {
    return fmi3InstantiateModelExchange(name, token, NULL, fmi3False, fmi3False, (void *)name,
                                        logger);
}
static int abi_enter_initialization(instance c, int tolerance_defined, double tolerance) {
    return fmi3EnterInitializationMode(c, tolerance_defined != 0, tolerance, 0.0, fmi3False, 0.0);
}
static int abi_exit_initialization(instance c) { return fmi3ExitInitializationMode(c); }
static int abi_set_reals(instance c, const vr_t *vr, size_t n, const double *x) {
    return fmi3SetFloat64(c, vr, n, x, n);
}
static int abi_get_reals(instance c, const vr_t *vr, size_t n, double *x) {
    return fmi3GetFloat64(c, vr, n, x, n);
}
static int abi_set_enumeration(instance c, vr_t vr, int x) {
    const fmi3Int64 v = x;
    return fmi3SetInt64(c, &vr, 1, &v, 1);
}
static int abi_set_boolean(instance c, vr_t vr, int x) {
    const fmi3Boolean v = x != 0;
    return fmi3SetBoolean(c, &vr, 1, &v, 1);
}
static int abi_get_string(instance c, vr_t vr) {
    fmi3String s = NULL;
    return fmi3GetString(c, &vr, 1, &s, 1);
}
static int abi_do_step(instance c, double t, double h) {
    fmi3Boolean event = fmi3True, terminate = fmi3True, early = fmi3True;
    fmi3Float64 last = -1.0;
    int s = fmi3DoStep(c, t, h, fmi3True, &event, &terminate, &early, &last);
    /* The out-arguments are defined when the step was carried out. */
    if (s > ST_DISCARD) return s;
    if (event || terminate || early) {
        printf("  FAILED: doStep reported an event, termination or early return\n");
        return ST_FATAL;
    }
    if (s == ST_OK && last != t + h) {
        printf("  FAILED: lastSuccessfulTime %.17g is not t + h\n", last);
        return ST_FATAL;
    }
    return s;
}
static int abi_directional(instance c, vr_t unknown, vr_t known, double seed, double *out) {
    return fmi3GetDirectionalDerivative(c, &unknown, 1, &known, 1, &seed, 1, out, 1);
}
static int abi_output_derivative(instance c, vr_t vr, double *out) {
    const fmi3Int32 order = 1;
    return fmi3GetOutputDerivatives(c, &vr, 1, &order, out, 1);
}
static int abi_terminate(instance c) { return fmi3Terminate(c); }
static int abi_reset(instance c) { return fmi3Reset(c); }
static void abi_free(instance c) { fmi3FreeInstance(c); }
static int abi_get_state(instance c, void **s) { return fmi3GetFMUState(c, s); }
static int abi_set_state(instance c, void *s) { return fmi3SetFMUState(c, s); }
static int abi_free_state(instance c, void **s) { return fmi3FreeFMUState(c, s); }
static int abi_serialized_size(instance c, void *s, size_t *n) {
    return fmi3SerializedFMUStateSize(c, s, n);
}
static int abi_serialize(instance c, void *s, unsigned char *b, size_t n) {
    return fmi3SerializeFMUState(c, s, b, n);
}
static int abi_deserialize(instance c, const unsigned char *b, size_t n, void **s) {
    return fmi3DeserializeFMUState(c, b, n, s);
}
#endif

#endif
