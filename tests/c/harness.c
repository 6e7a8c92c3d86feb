/* Drives the FMU's library through the FMI 2.0 C API as an importer would,
 * on any platform: loads it (dlopen or LoadLibrary), takes every function
 * through the official function-pointer types, and runs a fixed set of cases.
 * It prints a transcript of every status, every logged message and every
 * result (17 significant digits), so that the runs on different platforms can
 * be compared line by line (tests/python/test_platforms.py), and checks what it
 * can check on its own (expected statuses, bit-identical replays).
 *
 *   harness LIBRARY GUID [--save-state FILE | --load-state FILE]
 *
 * --save-state FILE  runs the portable-state case, writes the serialized FMU
 *                    state of its midpoint to FILE and prints the rest
 * --load-state FILE  restores that state in a fresh instance and prints the
 *                    rest from it (must equal what --save-state printed)
 *
 * Exit status: 0 when every check passed, 1 otherwise, 2 if loading failed. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"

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

enum {
    VR_U_D = 1, VR_H = 2, VR_V = 3, VR_M = 4, VR_MS = 5, VR_A = 6, VR_ALPHA = 7, VR_K = 8,
    VR_C = 9, VR_V_MAX = 10, VR_ANHYSTERETIC = 11, VR_SERIES = 12
};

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

static int load(library lib) {
    int missing = 0;
#define LOAD(name)                                                       \
    fmi2##name = (fmi2##name##TYPE *)lib_symbol(lib, "fmi2" #name);      \
    if (!fmi2##name) {                                                   \
        fprintf(stderr, "missing symbol fmi2" #name "\n");               \
        missing = 1;                                                     \
    }
    FUNCTIONS(LOAD)
    return missing;
}

static const char *fmu_guid;
static int failures = 0;

static const char *status_name(fmi2Status s) {
    static const char *names[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};
    return (unsigned)s < 6 ? names[s] : "?";
}

/* Every message the FMU logs goes into the transcript. */
static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char text[2048];
    va_list args;
    (void)env;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    printf("  log %s %s [%s]: %s\n", name ? name : "(null)", status_name(status),
           category ? category : "(null)", text);
}

static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

/* Prints the status of a call and checks it against the expected one. */
static fmi2Status expect(const char *what, fmi2Status got, fmi2Status want) {
    printf("%s -> %s\n", what, status_name(got));
    if (got != want) {
        printf("  FAILED: expected %s\n", status_name(want));
        failures++;
    }
    return got;
}

static void check(int ok, const char *what) {
    if (!ok) {
        printf("  FAILED: %s\n", what);
        failures++;
    }
}

static fmi2Component instantiate(const char *name) {
    fmi2Component c = fmi2Instantiate(name, fmi2CoSimulation, fmu_guid, "", &callbacks, fmi2False,
                                      fmi2False);
    check(c != NULL, "fmi2Instantiate returned NULL");
    return c;
}

static void set_real(fmi2Component c, fmi2ValueReference vr, double x) {
    char what[64];
    snprintf(what, sizeof what, "set vr %u = %.17g", (unsigned)vr, x);
    expect(what, fmi2SetReal(c, &vr, 1, &x), fmi2OK);
}

static double get_real(fmi2Component c, fmi2ValueReference vr) {
    double x = NAN;
    fmi2Status s = fmi2GetReal(c, &vr, 1, &x);
    if (s != fmi2OK) expect("get", s, fmi2OK);
    return x;
}

/* Setup with an optional tolerance, then initialization. */
static void initialize(fmi2Component c, int tolerance_defined, double tolerance) {
    expect("setup", fmi2SetupExperiment(c, tolerance_defined, tolerance, 0.0, fmi2False, 0.0),
           fmi2OK);
    expect("enter initialization", fmi2EnterInitializationMode(c), fmi2OK);
    expect("exit initialization", fmi2ExitInitializationMode(c), fmi2OK);
}

/* `n` samples per leg of the piecewise-linear path through `tips`. */
static int path(const double *tips, int ntips, int n, double *out) {
    int k = 0;
    for (int i = 0; i + 1 < ntips; i++)
        for (int j = 1; j <= n; j++) out[k++] = tips[i] + (tips[i + 1] - tips[i]) * j / n;
    return k;
}

static const double MAJOR_AND_MINOR[] = {0, 3e5, -3e5, 3e5, 5e4, 1.5e5, -1e5, 2e5, 1e5, -2e5, 3e5};
#define NTIPS (int)(sizeof MAJOR_AND_MINOR / sizeof MAJOR_AND_MINOR[0])
#define H 1e-3

/* One communication step with input `vr` = x, printing the outputs. */
static fmi2Status step(fmi2Component c, double t, fmi2ValueReference vr, double x,
                       fmi2Status want) {
    const fmi2ValueReference out[2] = {VR_V, VR_M};
    double y[2] = {NAN, NAN};
    fmi2SetReal(c, &vr, 1, &x);
    fmi2Status s = fmi2DoStep(c, t, H, fmi2True);
    if (s != want) expect("doStep", s, want);
    fmi2GetReal(c, out, 2, y);
    printf("t %.17g in %.17g v %.17g M %.17g\n", t + H, x, y[0], y[1]);
    return s;
}

/* Forward loops with nested minor loops, then the slopes at the end. */
static void case_loops(int curve) {
    printf("case loops, anhysteretic %d\n", curve);
    fmi2Component c = instantiate("loops");
    if (!c) return;
    const fmi2ValueReference vr_curve = VR_ANHYSTERETIC;
    expect("set anhysteretic", fmi2SetInteger(c, &vr_curve, 1, &curve), fmi2OK);
    initialize(c, fmi2False, 0.0);
    double h[400];
    int n = path(MAJOR_AND_MINOR, NTIPS, 25, h);
    for (int i = 0; i < n; i++) step(c, i * H, VR_H, h[i], fmi2OK);
    const fmi2ValueReference m = VR_M, vh = VR_H;
    const double dh = 1.0;
    double dm = NAN, rate = NAN;
    const fmi2Integer order = 1;
    const double slope = 1e5;
    expect("directional derivative", fmi2GetDirectionalDerivative(c, &m, 1, &vh, 1, &dh, &dm),
           fmi2OK);
    expect("input derivative", fmi2SetRealInputDerivatives(c, &vh, 1, &order, &slope), fmi2OK);
    expect("output derivative", fmi2GetRealOutputDerivatives(c, &m, 1, &order, &rate), fmi2OK);
    printf("dM/dH %.17g dM/dt %.17g\n", dm, rate);
    expect("terminate", fmi2Terminate(c), fmi2OK);
    fmi2FreeInstance(c);
}

/* The compensator alone: v for a path of u_d with minor loops. */
static void case_inverse(void) {
    printf("case inverse\n");
    fmi2Component c = instantiate("inverse");
    if (!c) return;
    initialize(c, fmi2False, 0.0);
    static const double tips[] = {0, 5e5, -5e5, 2e5, -1e5, 6e5};
    double u[200];
    int n = path(tips, 6, 30, u);
    for (int i = 0; i < n; i++) step(c, i * H, VR_U_D, u[i], fmi2OK);
    fmi2FreeInstance(c);
}

/* Triangle 0 -> A -> -A -> 0 over one period. */
static double triangle(double x, double amplitude) {
    x -= floor(x);
    if (x < 0.25) return amplitude * 4.0 * x;
    if (x < 0.75) return amplitude * (2.0 - 4.0 * x);
    return amplitude * (4.0 * x - 4.0);
}

/* Compensator driving the actuator inside the FMU: M must track u_d. */
static void case_series(void) {
    printf("case series\n");
    fmi2Component c = instantiate("series");
    if (!c) return;
    const fmi2ValueReference vr_series = VR_SERIES;
    const fmi2Boolean on = fmi2True;
    expect("set series", fmi2SetBoolean(c, &vr_series, 1, &on), fmi2OK);
    initialize(c, fmi2False, 0.0);
    double worst = 0.0;
    for (int i = 0; i < 1000; i++) {
        double u = triangle(i / 1000.0, 6e5);
        step(c, i * H, VR_U_D, u, fmi2OK);
        double e = fabs(get_real(c, VR_M) - u);
        if (e > worst) worst = e;
    }
    printf("max |M - u_d| %.17g\n", worst);
    check(worst < 0.1, "series tracking error above 0.1 A/m");
    fmi2FreeInstance(c);
}

/* Tunable parameters changed between steps. */
static void case_parameters(void) {
    printf("case parameters\n");
    fmi2Component c = instantiate("parameters");
    if (!c) return;
    initialize(c, fmi2False, 0.0);
    double h[400];
    int n = path(MAJOR_AND_MINOR, 4, 30, h);
    for (int i = 0; i < n; i++) {
        if (i == 40) {
            const fmi2ValueReference vr[3] = {VR_K, VR_A, VR_C};
            const double x[3] = {4000.0, 1.4e5, 0.2};
            expect("set k, a, c", fmi2SetReal(c, vr, 3, x), fmi2OK);
        }
        step(c, i * H, VR_H, h[i], fmi2OK);
    }
    fmi2FreeInstance(c);
}

/* The integrator's tolerance from fmi2SetupExperiment. */
static void case_tolerance(double tolerance) {
    printf("case tolerance %.17g\n", tolerance);
    fmi2Component c = instantiate("tolerance");
    if (!c) return;
    initialize(c, fmi2True, tolerance);
    double h[400];
    int n = path(MAJOR_AND_MINOR, 5, 20, h);
    for (int i = 0; i < n; i++) step(c, i * H, VR_H, h[i], fmi2OK);
    fmi2FreeInstance(c);
}

/* v_max reached: v saturates, the step warns once per excursion. */
static void case_field_limit(void) {
    printf("case field limit\n");
    fmi2Component c = instantiate("limit");
    if (!c) return;
    set_real(c, VR_V_MAX, 2e5);
    initialize(c, fmi2False, 0.0);
    static const double tips[] = {0, 7.4e5, 0, 7.4e5};
    double u[100];
    int n = path(tips, 4, 20, u);
    int warnings = 0;
    for (int i = 0; i < n; i++) {
        /* Warning exactly where u_d first becomes unreachable in an excursion. */
        fmi2SetReal(c, &(fmi2ValueReference){VR_U_D}, 1, &u[i]);
        fmi2Status s = fmi2DoStep(c, i * H, H, fmi2True);
        warnings += s == fmi2Warning;
        check(s == fmi2OK || s == fmi2Warning, "field-limit step neither OK nor Warning");
        printf("t %.17g u_d %.17g status %s v %.17g\n", (i + 1) * H, u[i], status_name(s),
               get_real(c, VR_V));
    }
    check(warnings == 2, "expected one warning per excursion (2)");
    fmi2FreeInstance(c);
}

static unsigned char *serialize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    expect("serialized size", fmi2SerializedFMUstateSize(c, s, size), fmi2OK);
    unsigned char *bytes = malloc(*size);
    expect("serialize", fmi2SerializeFMUstate(c, s, (fmi2Byte *)bytes, *size), fmi2OK);
    return bytes;
}

/* Replays from a saved FMU state, in memory and from its bytes, must repeat
 * the run bit for bit. */
static void case_state(void) {
    printf("case state\n");
    fmi2Component c = instantiate("state");
    if (!c) return;
    initialize(c, fmi2False, 0.0);
    static double h[400], m[3][150]; /* zeroed: compared whole */
    int n = path(MAJOR_AND_MINOR, 5, 30, h);
    for (int i = 0; i < 60; i++) step(c, i * H, VR_H, h[i], fmi2OK);
    fmi2FMUstate s = NULL, restored = NULL;
    expect("get state", fmi2GetFMUstate(c, &s), fmi2OK);
    size_t size = 0;
    unsigned char *bytes = serialize(c, s, &size);
    printf("serialized %u bytes\n", (unsigned)size);
    for (int pass = 0; pass < 3; pass++) {
        if (pass == 1) expect("set state", fmi2SetFMUstate(c, s), fmi2OK);
        if (pass == 2) {
            expect("deserialize",
                   fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size, &restored), fmi2OK);
            expect("set restored state", fmi2SetFMUstate(c, restored), fmi2OK);
        }
        for (int i = 60; i < n; i++) {
            step(c, i * H, VR_H, h[i], fmi2OK);
            m[pass][i - 60] = get_real(c, VR_M);
        }
    }
    check(memcmp(m[0], m[1], sizeof m[0]) == 0, "replay from the FMU state differs");
    check(memcmp(m[0], m[2], sizeof m[0]) == 0, "replay from the serialized state differs");
    expect("free state", fmi2FreeFMUstate(c, &s), fmi2OK);
    expect("free restored state", fmi2FreeFMUstate(c, &restored), fmi2OK);

    /* Corrupt bytes: refused with a message, nothing changed. */
    unsigned char *bad = malloc(size);
    memcpy(bad, bytes, size);
    bad[size - 3] ^= 0x10;
    expect("deserialize a flipped payload bit",
           fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bad, size, &restored), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    expect("deserialize a truncated state",
           fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size - 1, &restored), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    memcpy(bad, bytes, size);
    bad[0] = 'X';
    expect("deserialize wrong magic",
           fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bad, size, &restored), fmi2Error);
    free(bad);
    free(bytes);
    fmi2FreeInstance(c);
}

/* Bad input: NULLs, wrong states, bad values; each refused with a message. */
static void case_bad_input(void) {
    printf("case bad input\n");
    check(fmi2Instantiate("bad", fmi2CoSimulation, "{not-the-guid}", "", &callbacks, fmi2False,
                          fmi2False) == NULL,
          "a wrong GUID was accepted");
    check(fmi2Instantiate("bad", fmi2ModelExchange, fmu_guid, "", &callbacks, fmi2False,
                          fmi2False) == NULL,
          "Model Exchange was accepted");
    check(fmi2Instantiate("", fmi2CoSimulation, fmu_guid, "", &callbacks, fmi2False, fmi2False) ==
              NULL,
          "an empty instance name was accepted");
    check(fmi2Instantiate("bad", fmi2CoSimulation, fmu_guid, "", NULL, fmi2False, fmi2False) == NULL,
          "NULL callbacks were accepted");

    const fmi2ValueReference u = VR_U_D;
    double x = 0.0;
    expect("doStep on NULL", fmi2DoStep(NULL, 0.0, H, fmi2True), fmi2Error);
    expect("getReal on NULL", fmi2GetReal(NULL, &u, 1, &x), fmi2Error);
    fmi2FreeInstance(NULL);

    fmi2Component c = instantiate("bad");
    if (!c) return;
    expect("doStep before initialization", fmi2DoStep(c, 0.0, H, fmi2True), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    expect("exit initialization before enter", fmi2ExitInitializationMode(c), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);

    const double nan = NAN, negative = -1.0, inf = INFINITY;
    const fmi2ValueReference k = VR_K, unknown = 99, alpha = VR_ALPHA;
    const double big_alpha = 10.0;
    expect("setReal NULL vr", fmi2SetReal(c, NULL, 1, &x), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    expect("setReal NULL value", fmi2SetReal(c, &u, 1, NULL), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    expect("setReal u_d = NaN", fmi2SetReal(c, &u, 1, &nan), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    expect("setReal u_d = Inf", fmi2SetReal(c, &u, 1, &inf), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    expect("setReal k = -1", fmi2SetReal(c, &k, 1, &negative), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    expect("setReal alpha = 10", fmi2SetReal(c, &alpha, 1, &big_alpha), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    expect("setReal unknown vr 99", fmi2SetReal(c, &unknown, 1, &x), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    const fmi2ValueReference curve = VR_ANHYSTERETIC;
    const fmi2Integer seven = 7;
    expect("setInteger anhysteretic = 7", fmi2SetInteger(c, &curve, 1, &seven), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    fmi2String str = NULL;
    expect("getString u_d", fmi2GetString(c, &u, 1, &str), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);

    initialize(c, fmi2False, 0.0);
    expect("doStep h = 0", fmi2DoStep(c, 0.0, 0.0, fmi2True), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    initialize(c, fmi2False, 0.0);
    expect("doStep h = NaN", fmi2DoStep(c, 0.0, nan, fmi2True), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    initialize(c, fmi2False, 0.0);
    expect("doStep from the wrong time", fmi2DoStep(c, 0.5, H, fmi2True), fmi2Error);
    expect("reset", fmi2Reset(c), fmi2OK);
    initialize(c, fmi2False, 0.0);
    expect("setupExperiment after initialization",
           fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2Error);
    fmi2FreeInstance(c);
}

/* The portable-state case: a run whose midpoint state can be written by one
 * platform and read by another. */
static double PORTABLE[400];
static int portable_path(void) { return path(MAJOR_AND_MINOR, NTIPS, 20, PORTABLE); }

static int write_file(const char *file, const unsigned char *bytes, size_t size) {
    FILE *f = fopen(file, "wb");
    if (!f || fwrite(bytes, 1, size, f) != size) {
        fprintf(stderr, "cannot write %s\n", file);
        if (f) fclose(f);
        return 1;
    }
    return fclose(f) != 0;
}

static unsigned char *read_file(const char *file, size_t *size) {
    FILE *f = fopen(file, "rb");
    if (!f) return NULL;
    unsigned char *bytes = malloc(1 << 16);
    *size = fread(bytes, 1, 1 << 16, f);
    fclose(f);
    return bytes;
}

static int save_state(const char *file) {
    printf("case portable state: save\n");
    fmi2Component c = instantiate("portable");
    if (!c) return 1;
    const fmi2ValueReference vr_series = VR_SERIES;
    const fmi2Boolean on = fmi2True;
    expect("set series", fmi2SetBoolean(c, &vr_series, 1, &on), fmi2OK);
    initialize(c, fmi2False, 0.0);
    int n = portable_path();
    for (int i = 0; i < n / 2; i++) step(c, i * H, VR_U_D, 2.0 * PORTABLE[i], fmi2OK);
    fmi2FMUstate s = NULL;
    expect("get state", fmi2GetFMUstate(c, &s), fmi2OK);
    size_t size = 0;
    unsigned char *bytes = serialize(c, s, &size);
    int err = write_file(file, bytes, size);
    free(bytes);
    fmi2FreeFMUstate(c, &s);
    printf("continuation\n");
    for (int i = n / 2; i < n; i++) step(c, i * H, VR_U_D, 2.0 * PORTABLE[i], fmi2OK);
    fmi2FreeInstance(c);
    return err;
}

static int load_state(const char *file) {
    printf("case portable state: load\n");
    size_t size = 0;
    unsigned char *bytes = read_file(file, &size);
    if (!bytes) {
        fprintf(stderr, "cannot read %s\n", file);
        return 1;
    }
    fmi2Component c = instantiate("portable");
    if (!c) return 1;
    fmi2FMUstate s = NULL;
    expect("deserialize", fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size, &s), fmi2OK);
    expect("set state", fmi2SetFMUstate(c, s), fmi2OK);
    free(bytes);
    fmi2FreeFMUstate(c, &s);
    int n = portable_path();
    printf("continuation\n");
    for (int i = n / 2; i < n; i++) step(c, i * H, VR_U_D, 2.0 * PORTABLE[i], fmi2OK);
    fmi2FreeInstance(c);
    return 0;
}

int main(int argc, char **argv) {
    if (argc != 3 && argc != 5) {
        fprintf(stderr, "usage: %s LIBRARY GUID [--save-state FILE | --load-state FILE]\n",
                argv[0]);
        return 2;
    }
    library lib = lib_open(argv[1]);
    if (!lib) {
        fprintf(stderr, "cannot load %s: %s\n", argv[1], lib_error());
        return 2;
    }
    if (load(lib)) {
        lib_close(lib);
        return 2;
    }
    fmu_guid = argv[2];
    int err = 0;
    if (argc == 5 && strcmp(argv[3], "--save-state") == 0) {
        err = save_state(argv[4]);
    } else if (argc == 5 && strcmp(argv[3], "--load-state") == 0) {
        err = load_state(argv[4]);
    } else if (argc == 5) {
        fprintf(stderr, "unknown option %s\n", argv[3]);
        err = 2;
    } else {
        printf("FMI %s, types platform %s\n", fmi2GetVersion(), fmi2GetTypesPlatform());
        case_loops(1);
        case_loops(2);
        case_inverse();
        case_series();
        case_parameters();
        case_tolerance(1e-10);
        case_tolerance(1e-4);
        case_field_limit();
        case_state();
        case_bad_input();
    }
    printf("%d failed checks\n", failures);
    lib_close(lib);
    return err ? err : failures != 0;
}
