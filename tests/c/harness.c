/* Loads the FMU's shared library with dlopen, takes every FMI 2.0 function
 * through the official function-pointer types, and runs a compensated
 * triangle in series mode, printing the tracking error |M - u_d|.
 *
 *   harness LIBRARY GUID
 *
 * Exit status: 0 on success, 1 if any call failed, 2 if loading failed. */
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2FunctionTypes.h"

enum { VR_U_D = 1, VR_H = 2, VR_V = 3, VR_M = 4, VR_SERIES = 12 };

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env;
    va_list args;
    va_start(args, message);
    fprintf(stderr, "[%s] %s (status %d): ", name ? name : "?", category ? category : "?", (int)status);
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

#define FUNCTIONS(X) \
    X(GetTypesPlatform) X(GetVersion) X(SetDebugLogging) X(Instantiate) X(FreeInstance) \
    X(SetupExperiment) X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate) X(Reset) \
    X(GetReal) X(GetInteger) X(GetBoolean) X(GetString) X(SetReal) X(SetInteger) X(SetBoolean) \
    X(SetString) X(GetFMUstate) X(SetFMUstate) X(FreeFMUstate) X(SerializedFMUstateSize) \
    X(SerializeFMUstate) X(DeSerializeFMUstate) X(GetDirectionalDerivative) \
    X(SetRealInputDerivatives) X(GetRealOutputDerivatives) X(DoStep) X(CancelStep) X(GetStatus) \
    X(GetRealStatus) X(GetIntegerStatus) X(GetBooleanStatus) X(GetStringStatus)

#define DECLARE(name) static fmi2##name##TYPE *fmi2##name;
FUNCTIONS(DECLARE)

static int load(void *lib) {
    int missing = 0;
#define LOAD(name)                                                   \
    fmi2##name = (fmi2##name##TYPE *)dlsym(lib, "fmi2" #name);       \
    if (!fmi2##name) {                                               \
        fprintf(stderr, "missing symbol fmi2" #name "\n");           \
        missing = 1;                                                 \
    }
    FUNCTIONS(LOAD)
    return missing;
}

#define CHECK(call)                                                            \
    do {                                                                       \
        fmi2Status s_ = (call);                                                \
        if (s_ > fmi2Warning) {                                                \
            fprintf(stderr, "%s:%d: %s returned %d\n", __FILE__, __LINE__, #call, \
                    (int)s_);                                                  \
            failed = 1;                                                        \
            goto done;                                                         \
        }                                                                      \
    } while (0)

/* Triangle 0 -> A -> -A -> 0 over one period. */
static double triangle(double x, double amplitude) {
    x -= floor(x);
    if (x < 0.25) return amplitude * 4.0 * x;
    if (x < 0.75) return amplitude * (2.0 - 4.0 * x);
    return amplitude * (4.0 * x - 4.0);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s LIBRARY GUID\n", argv[0]);
        return 2;
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    if (load(lib)) {
        dlclose(lib);
        return 2;
    }
    printf("FMI %s, platform %s\n", fmi2GetVersion(), fmi2GetTypesPlatform());

    int failed = 0;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("harness", fmi2CoSimulation, argv[2], "", &callbacks,
                                      fmi2False, fmi2False);
    fmi2FMUstate state = NULL;
    fmi2Byte *bytes = NULL;
    if (!c) {
        fprintf(stderr, "fmi2Instantiate returned NULL\n");
        dlclose(lib);
        return 1;
    }

    const double h = 1e-3, stop = 2.0, amplitude = 3e5;
    const fmi2ValueReference vr_series = VR_SERIES, vr_u = VR_U_D, vr_out[2] = {VR_V, VR_M};
    const fmi2Boolean on = fmi2True;
    CHECK(fmi2SetupExperiment(c, fmi2True, 1e-8, 0.0, fmi2True, stop));
    CHECK(fmi2EnterInitializationMode(c));
    CHECK(fmi2SetBoolean(c, &vr_series, 1, &on));
    CHECK(fmi2ExitInitializationMode(c));

    double worst = 0.0, sum = 0.0;
    long n = 0;
    for (double t = 0.0; t < stop - 0.5 * h; t = (double)(n + 1) * h, n++) {
        double u = triangle(t / stop, amplitude);
        double out[2];
        CHECK(fmi2SetReal(c, &vr_u, 1, &u));
        CHECK(fmi2DoStep(c, t, h, fmi2True));
        CHECK(fmi2GetReal(c, vr_out, 2, out));
        double u_end = u; /* held input: the output is M at the held u_d */
        double e = fabs(out[1] - u_end);
        if (e > worst) worst = e;
        sum += e * e;
        if (n == 1000) {
            /* Serialize mid-run and restore: the run must continue unchanged. */
            size_t size = 0;
            CHECK(fmi2GetFMUstate(c, &state));
            CHECK(fmi2SerializedFMUstateSize(c, state, &size));
            bytes = malloc(size);
            CHECK(fmi2SerializeFMUstate(c, state, bytes, size));
            CHECK(fmi2FreeFMUstate(c, &state));
            CHECK(fmi2DeSerializeFMUstate(c, bytes, size, &state));
            CHECK(fmi2SetFMUstate(c, state));
            CHECK(fmi2FreeFMUstate(c, &state));
        }
    }
    printf("steps %ld  max |M - u_d| = %.6g A/m (%.3g of amplitude)  rms = %.6g A/m\n", n, worst,
           worst / amplitude, sqrt(sum / (double)n));
    CHECK(fmi2Terminate(c));

done:
    if (state) fmi2FreeFMUstate(c, &state);
    free(bytes);
    fmi2FreeInstance(c);
    dlclose(lib);
    return failed;
}
