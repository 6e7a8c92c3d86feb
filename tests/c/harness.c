/* Drives the FMU's library through its C API as an importer would, through
 * FMI 2.0 or (compiled with -DFMI_VERSION=3) FMI 3.0 (abi.h), on any
 * platform: loads it (dlopen or LoadLibrary), takes every function through
 * the official function-pointer types, and runs a fixed set of cases.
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
 *                    rest from it (must equal what --save-state printed,
 *                    whichever platform and ABI wrote it)
 *
 * The lines of results ("t ...") are the same through both ABIs, bit for bit.
 *
 * Exit status: 0 when every check passed, 1 otherwise, 2 if loading failed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "abi.h"

enum {
    VR_TIME = 0, VR_U_D = 1, VR_H = 2, VR_V = 3, VR_M = 4, VR_MS = 5, VR_A = 6, VR_ALPHA = 7,
    VR_K = 8, VR_C = 9, VR_V_MAX = 10, VR_ANHYSTERETIC = 11, VR_SERIES = 12, VR_TOLERANCE = 13
};

static const char *fmu_guid;
static int failures = 0;

/* Prints the status of a call and checks it against the expected one. */
static int expect(const char *what, int got, int want) {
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

static instance instantiate(const char *name) {
    instance c = abi_instantiate(name, fmu_guid);
    check(c != NULL, "instantiation returned NULL");
    return c;
}

static void set_real(instance c, vr_t vr, double x) {
    char what[64];
    snprintf(what, sizeof what, "set vr %u = %.17g", (unsigned)vr, x);
    expect(what, abi_set_reals(c, &vr, 1, &x), ST_OK);
}

static double get_real(instance c, vr_t vr) {
    double x = NAN;
    int s = abi_get_reals(c, &vr, 1, &x);
    if (s != ST_OK) expect("get", s, ST_OK);
    return x;
}

/* Setup with an optional tolerance, then initialization. */
static void initialize(instance c, int tolerance_defined, double tolerance) {
    expect("enter initialization", abi_enter_initialization(c, tolerance_defined, tolerance), ST_OK);
    expect("exit initialization", abi_exit_initialization(c), ST_OK);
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
static int step(instance c, double t, vr_t vr, double x, int want) {
    const vr_t out[2] = {VR_V, VR_M};
    double y[2] = {NAN, NAN};
    abi_set_reals(c, &vr, 1, &x);
    int s = abi_do_step(c, t, H);
    if (s != want) expect("doStep", s, want);
    abi_get_reals(c, out, 2, y);
    printf("t %.17g in %.17g v %.17g M %.17g\n", t + H, x, y[0], y[1]);
    return s;
}

/* Forward loops with nested minor loops, then the slopes at the end. */
static void case_loops(int curve) {
    printf("case loops, anhysteretic %d\n", curve);
    instance c = instantiate("loops");
    if (!c) return;
    expect("set anhysteretic", abi_set_enumeration(c, VR_ANHYSTERETIC, curve), ST_OK);
    initialize(c, 0, 0.0);
    double h[400];
    int n = path(MAJOR_AND_MINOR, NTIPS, 25, h);
    for (int i = 0; i < n; i++) step(c, i * H, VR_H, h[i], ST_OK);
    double dm = NAN, rate = NAN;
    expect("directional derivative", abi_directional(c, VR_M, VR_H, 1.0, &dm), ST_OK);
#if FMI_VERSION == 2
    /* Output derivatives in the direction of an input slope (FMI 2.0 only). */
    const fmi2ValueReference vh = VR_H;
    const fmi2Integer order = 1;
    const double slope = 1e5;
    expect("input derivative", fmi2SetRealInputDerivatives(c, &vh, 1, &order, &slope), ST_OK);
#endif
    expect("output derivative", abi_output_derivative(c, VR_M, &rate), ST_OK);
    printf("dM/dH %.17g dM/dt %.17g\n", dm, rate);
    expect("terminate", abi_terminate(c), ST_OK);
    abi_free(c);
}

/* The compensator alone: v for a path of u_d with minor loops. */
static void case_inverse(void) {
    printf("case inverse\n");
    instance c = instantiate("inverse");
    if (!c) return;
    initialize(c, 0, 0.0);
    static const double tips[] = {0, 5e5, -5e5, 2e5, -1e5, 6e5};
    double u[200];
    int n = path(tips, 6, 30, u);
    for (int i = 0; i < n; i++) step(c, i * H, VR_U_D, u[i], ST_OK);
    abi_free(c);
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
    instance c = instantiate("series");
    if (!c) return;
    expect("set series", abi_set_boolean(c, VR_SERIES, 1), ST_OK);
    initialize(c, 0, 0.0);
    double worst = 0.0;
    for (int i = 0; i < 1000; i++) {
        double u = triangle(i / 1000.0, 6e5);
        step(c, i * H, VR_U_D, u, ST_OK);
        double e = fabs(get_real(c, VR_M) - u);
        if (e > worst) worst = e;
    }
    printf("max |M - u_d| %.17g\n", worst);
    check(worst < 0.1, "series tracking error above 0.1 A/m");
    abi_free(c);
}

/* Tunable parameters changed between steps. */
static void case_parameters(void) {
    printf("case parameters\n");
    instance c = instantiate("parameters");
    if (!c) return;
    initialize(c, 0, 0.0);
    double h[400];
    int n = path(MAJOR_AND_MINOR, 4, 30, h);
    for (int i = 0; i < n; i++) {
        if (i == 40) {
            const vr_t vr[3] = {VR_K, VR_A, VR_C};
            const double x[3] = {4000.0, 1.4e5, 0.2};
            expect("set k, a, c", abi_set_reals(c, vr, 3, x), ST_OK);
        }
        step(c, i * H, VR_H, h[i], ST_OK);
    }
    abi_free(c);
}

/* The integrator's tolerance: the importer's (which can only tighten it) and
 * the parameter (which can loosen it). */
static void case_tolerance(double importer, double parameter) {
    printf("case tolerance %.17g parameter %.17g\n", importer, parameter);
    instance c = instantiate("tolerance");
    if (!c) return;
    set_real(c, VR_TOLERANCE, parameter);
    initialize(c, 1, importer);
    double h[400];
    int n = path(MAJOR_AND_MINOR, 5, 20, h);
    for (int i = 0; i < n; i++) step(c, i * H, VR_H, h[i], ST_OK);
    abi_free(c);
}

/* v_max reached: v saturates, the step warns once per excursion. */
static void case_field_limit(void) {
    printf("case field limit\n");
    instance c = instantiate("limit");
    if (!c) return;
    set_real(c, VR_V_MAX, 2e5);
    initialize(c, 0, 0.0);
    static const double tips[] = {0, 7.4e5, 0, 7.4e5};
    double u[100];
    int n = path(tips, 4, 20, u);
    int warnings = 0;
    for (int i = 0; i < n; i++) {
        /* Warning exactly where u_d first becomes unreachable in an excursion. */
        abi_set_reals(c, &(vr_t){VR_U_D}, 1, &u[i]);
        int s = abi_do_step(c, i * H, H);
        warnings += s == ST_WARNING;
        check(s == ST_OK || s == ST_WARNING, "field-limit step neither ST_OK nor Warning");
        printf("t %.17g u_d %.17g status %s v %.17g\n", (i + 1) * H, u[i], status_name(s),
               get_real(c, VR_V));
    }
    check(warnings == 2, "expected one warning per excursion (2)");
    abi_free(c);
}

static unsigned char *serialize(instance c, void *s, size_t *size) {
    expect("serialized size", abi_serialized_size(c, s, size), ST_OK);
    unsigned char *bytes = malloc(*size);
    expect("serialize", abi_serialize(c, s, bytes, *size), ST_OK);
    return bytes;
}

/* Replays from a saved FMU state, in memory and from its bytes, must repeat
 * the run bit for bit. */
static void case_state(void) {
    printf("case state\n");
    instance c = instantiate("state");
    if (!c) return;
    initialize(c, 0, 0.0);
    static double h[400], m[3][150]; /* zeroed: compared whole */
    int n = path(MAJOR_AND_MINOR, 5, 30, h);
    for (int i = 0; i < 60; i++) step(c, i * H, VR_H, h[i], ST_OK);
    void *s = NULL, *restored = NULL;
    expect("get state", abi_get_state(c, &s), ST_OK);
    size_t size = 0;
    unsigned char *bytes = serialize(c, s, &size);
    printf("serialized %u bytes\n", (unsigned)size);
    for (int pass = 0; pass < 3; pass++) {
        if (pass == 1) expect("set state", abi_set_state(c, s), ST_OK);
        if (pass == 2) {
            expect("deserialize", abi_deserialize(c, bytes, size, &restored), ST_OK);
            expect("set restored state", abi_set_state(c, restored), ST_OK);
        }
        for (int i = 60; i < n; i++) {
            step(c, i * H, VR_H, h[i], ST_OK);
            m[pass][i - 60] = get_real(c, VR_M);
        }
    }
    check(memcmp(m[0], m[1], sizeof m[0]) == 0, "replay from the FMU state differs");
    check(memcmp(m[0], m[2], sizeof m[0]) == 0, "replay from the serialized state differs");
    expect("free state", abi_free_state(c, &s), ST_OK);
    expect("free restored state", abi_free_state(c, &restored), ST_OK);

    /* Corrupt bytes: refused with a message, nothing changed. */
    unsigned char *bad = malloc(size);
    memcpy(bad, bytes, size);
    bad[size - 3] ^= 0x10;
    expect("deserialize a flipped payload bit", abi_deserialize(c, bad, size, &restored), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("deserialize a truncated state", abi_deserialize(c, bytes, size - 1, &restored), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    memcpy(bad, bytes, size);
    bad[0] = 'X';
    expect("deserialize wrong magic", abi_deserialize(c, bad, size, &restored), ST_ERROR);
    free(bad);
    free(bytes);
    abi_free(c);
}

/* Bad input: NULLs, wrong states, bad values; each refused with a message. */
static void case_bad_input(void) {
    printf("case bad input\n");
    check(abi_instantiate("bad", "{not-the-token}") == NULL, "a wrong GUID was accepted");
    check(abi_instantiate_other_type("bad", fmu_guid) == NULL, "Model Exchange was accepted");
    check(abi_instantiate("", fmu_guid) == NULL, "an empty instance name was accepted");
#if FMI_VERSION == 2
    check(fmi2Instantiate("bad", fmi2CoSimulation, fmu_guid, "", NULL, fmi2False, fmi2False) == NULL,
          "NULL callbacks were accepted");
#else
    check(fmi3InstantiateScheduledExecution("bad", fmu_guid, NULL, fmi3False, fmi3False, "bad",
                                            logger, NULL, NULL, NULL) == NULL,
          "Scheduled Execution was accepted");
#endif

    const vr_t u = VR_U_D;
    double x = 0.0;
    expect("doStep on NULL", abi_do_step(NULL, 0.0, H), ST_ERROR);
    expect("getReal on NULL", abi_get_reals(NULL, &u, 1, &x), ST_ERROR);
    abi_free(NULL);

    instance c = instantiate("bad");
    if (!c) return;
    expect("doStep before initialization", abi_do_step(c, 0.0, H), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("exit initialization before enter", abi_exit_initialization(c), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);

    const double nan = NAN, negative = -1.0, inf = INFINITY, big_alpha = 10.0;
    const vr_t k = VR_K, unknown = 99, alpha = VR_ALPHA;
    expect("setReal NULL vr", abi_set_reals(c, NULL, 1, &x), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("setReal NULL value", abi_set_reals(c, &u, 1, NULL), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("setReal u_d = NaN", abi_set_reals(c, &u, 1, &nan), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("setReal u_d = Inf", abi_set_reals(c, &u, 1, &inf), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("setReal k = -1", abi_set_reals(c, &k, 1, &negative), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("setReal alpha = 10", abi_set_reals(c, &alpha, 1, &big_alpha), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("setReal unknown vr 99", abi_set_reals(c, &unknown, 1, &x), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("set anhysteretic = 7", abi_set_enumeration(c, VR_ANHYSTERETIC, 7), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("getString u_d", abi_get_string(c, u), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
#if FMI_VERSION == 3
    float f = 0.0f;
    expect("getFloat32 u_d", fmi3GetFloat32(c, &u, 1, &f, 1), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("getFloat64 with nValues != nvr", fmi3GetFloat64(c, &u, 1, &x, 2), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    expect("setTime (Model Exchange)", fmi3SetTime(c, 1.0), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    initialize(c, 0, 0.0);
    expect("enterEventMode (eventModeUsed = false)", fmi3EnterEventMode(c), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
#else
    expect("enterEventMode (Model Exchange)", fmi2EnterEventMode(c), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
#endif

    initialize(c, 0, 0.0);
    expect("doStep h = 0", abi_do_step(c, 0.0, 0.0), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    initialize(c, 0, 0.0);
    expect("doStep h = NaN", abi_do_step(c, 0.0, nan), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    initialize(c, 0, 0.0);
    expect("doStep from the wrong time", abi_do_step(c, 0.5, H), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    initialize(c, 0, 0.0);
    expect("enter initialization again", abi_enter_initialization(c, 0, 0.0), ST_ERROR);
    abi_free(c);
}

#if FMI_VERSION == 3
/* What FMI 3.0 adds: variable dependencies, adjoint derivatives. */
static void case_fmi3(void) {
    printf("case fmi3\n");
    instance c = instantiate("fmi3");
    if (!c) return;
    /* Before initialization, and after it (queried in Terminated: the
     * standard does not list them in Step Mode). */
    for (int phase = 0; phase < 2; phase++) {
        if (phase == 1) {
            initialize(c, 0, 0.0);
            expect("terminate", abi_terminate(c), ST_OK);
        }
        const vr_t outputs[2] = {VR_V, VR_M};
        for (int j = 0; j < 2; j++) {
            size_t n = 0;
            if (expect("number of dependencies",
                       fmi3GetNumberOfVariableDependencies(c, outputs[j], &n), ST_OK) != ST_OK ||
                n > 16)
                continue;
            size_t ei[16], ej[16];
            fmi3ValueReference vrs[16];
            fmi3DependencyKind kinds[16];
            if (expect("dependencies",
                       fmi3GetVariableDependencies(c, outputs[j], ei, vrs, ej, kinds, n),
                       ST_OK) != ST_OK)
                continue;
            printf("%s vr %u depends on", phase ? "after initialization" : "before",
                   (unsigned)outputs[j]);
            for (size_t i = 0; i < n; i++) printf(" %u", (unsigned)vrs[i]);
            printf("\n");
        }
        size_t n = 0;
        expect("dependencies of an unknown vr",
               fmi3GetNumberOfVariableDependencies(c, 99, &n), ST_ERROR);
        expect("reset", abi_reset(c), ST_OK);
    }
    initialize(c, 0, 0.0);
    for (int i = 0; i < 30; i++) {
        /* Quietly: only the cases both ABIs run print result lines. */
        const vr_t vr[2] = {VR_U_D, VR_H};
        const double x[2] = {2e4 * i, 1e4 * i};
        abi_set_reals(c, vr, 2, x);
        check(abi_do_step(c, i * H, H) == ST_OK, "fmi3 case step");
    }
    const vr_t unknowns[2] = {VR_V, VR_M}, knowns[2] = {VR_U_D, VR_H};
    const double seed[2] = {1.0, 1.0};
    double d[2], a[2];
    expect("directional", fmi3GetDirectionalDerivative(c, unknowns, 2, knowns, 2, seed, 2, d, 2),
           ST_OK);
    expect("adjoint", fmi3GetAdjointDerivative(c, unknowns, 2, knowns, 2, seed, 2, a, 2), ST_OK);
    printf("J*1 = %.17g %.17g, J^T*1 = %.17g %.17g\n", d[0], d[1], a[0], a[1]);
    /* J = [[dv/du, 0], [0, dM/dH]] (not in series): J*1 and J^T*1 agree. */
    check(d[0] == a[0] && d[1] == a[1], "the adjoint is not the transpose");
    abi_free(c);
}

/* Event Mode as a master that evaluates direct feedthrough uses it: at each
 * communication point Event Mode with the inputs of that instant, v read
 * there, then Step Mode and the step, whose held input makes the v after it
 * the same value. */
static void case_event_mode(void) {
    printf("case event mode\n");
    instance c = fmi3InstantiateCoSimulation("events", fmu_guid, NULL, fmi3False, fmi3False,
                                             fmi3True, fmi3False, NULL, 0, "events", logger,
                                             NULL);
    check(c != NULL, "instantiation with eventModeUsed returned NULL");
    if (!c) return;
    initialize(c, 0, 0.0);
    expect("doStep in Event Mode", abi_do_step(c, 0.0, H), ST_ERROR);
    expect("reset", abi_reset(c), ST_OK);
    initialize(c, 0, 0.0);
    fmi3Boolean flags[5] = {1, 1, 1, 1, 1};
    fmi3Float64 next = 1.0;
    expect("update discrete states",
           fmi3UpdateDiscreteStates(c, &flags[0], &flags[1], &flags[2], &flags[3], &flags[4],
                                    &next),
           ST_OK);
    check(!flags[0] && !flags[1] && !flags[2] && !flags[3] && !flags[4],
          "an update of discrete states was asked for");
    expect("enter Step Mode", fmi3EnterStepMode(c), ST_OK);
    const vr_t u = VR_U_D, v = VR_V;
    for (int i = 0; i < 20; i++) {
        const double x = 3e4 * (i < 10 ? i : 20 - i);
        int ok = (int)fmi3EnterEventMode(c) == ST_OK && abi_set_reals(c, &u, 1, &x) == ST_OK;
        double at = NAN, after = NAN;
        ok = ok && abi_get_reals(c, &v, 1, &at) == ST_OK && (int)fmi3EnterStepMode(c) == ST_OK;
        ok = ok && abi_do_step(c, i * H, H) == ST_OK && abi_get_reals(c, &v, 1, &after) == ST_OK;
        check(ok, "event mode step");
        check(at == after, "v in Event Mode differs from v after the held step");
        printf("event u_d %.17g v %.17g\n", x, at);
    }
    abi_free(c);
}
#endif

/* The portable-state case: a run whose midpoint state can be written by one
 * platform (or ABI) and read by another. */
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
    instance c = instantiate("portable");
    if (!c) return 1;
    expect("set series", abi_set_boolean(c, VR_SERIES, 1), ST_OK);
    initialize(c, 0, 0.0);
    int n = portable_path();
    for (int i = 0; i < n / 2; i++) step(c, i * H, VR_U_D, 2.0 * PORTABLE[i], ST_OK);
    void *s = NULL;
    expect("get state", abi_get_state(c, &s), ST_OK);
    size_t size = 0;
    unsigned char *bytes = serialize(c, s, &size);
    int err = write_file(file, bytes, size);
    free(bytes);
    abi_free_state(c, &s);
    printf("continuation\n");
    for (int i = n / 2; i < n; i++) step(c, i * H, VR_U_D, 2.0 * PORTABLE[i], ST_OK);
    abi_free(c);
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
    instance c = instantiate("portable");
    if (!c) return 1;
    void *s = NULL;
    expect("deserialize", abi_deserialize(c, bytes, size, &s), ST_OK);
    expect("set state", abi_set_state(c, s), ST_OK);
    free(bytes);
    abi_free_state(c, &s);
    int n = portable_path();
    printf("continuation\n");
    for (int i = n / 2; i < n; i++) step(c, i * H, VR_U_D, 2.0 * PORTABLE[i], ST_OK);
    abi_free(c);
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
    if (abi_load(lib)) {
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
        printf("FMI %s\n", abi_version());
        case_loops(1);
        case_loops(2);
        case_inverse();
        case_series();
        case_parameters();
        case_tolerance(1e-10, 1e-8);
        case_tolerance(1e-4, 1e-8);
        case_tolerance(1e-4, 1e-5);
        case_field_limit();
        case_state();
        case_bad_input();
#if FMI_VERSION == 3
        case_fmi3();
        case_event_mode();
#endif
    }
    printf("%d failed checks\n", failures);
    lib_close(lib);
    return err ? err : failures != 0;
}
