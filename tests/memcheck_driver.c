/*
 * A minimal FMI 2.0 co-simulation importer for tests/memcheck: loads the
 * FMU's shared library with dlopen and drives it through whole life cycles
 * (instantiate, initialize, simulate, get and set, FMU states saved,
 * restored, serialized and deserialized, misuse and refused values, freed
 * state pointers, a failing integration, reset, terminate, free with states
 * still live), two instances at once on
 * two threads. Run under valgrind it shows invalid accesses and leaks; on
 * its own it checks every status and exits non-zero on a surprise.
 *
 * usage: memcheck_driver LIBRARY GUID
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The FMI 2.0 types this driver needs (fmi2TypesPlatform.h,
 * fmi2FunctionTypes.h). */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
#define fmi2True 1
#define fmi2False 0
typedef const char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

static struct {
    fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
    void (*FreeInstance)(fmi2Component);
    fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                  fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*Terminate)(fmi2Component);
    fmi2Status (*Reset)(fmi2Component);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
    fmi2Status (*GetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]);
    fmi2Status (*GetString)(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference[], size_t,
                             const fmi2Boolean[]);
    fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
    fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate *);
    fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t *);
    fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
    fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate *);
    fmi2Status (*GetRealOutputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t,
                                           const fmi2Integer[], fmi2Real[]);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*CancelStep)(fmi2Component);
    fmi2Status (*GetRealStatus)(fmi2Component, fmi2StatusKind, fmi2Real *);
    fmi2Status (*SetTime)(fmi2Component, fmi2Real);
} fmi;

static const char *guid;
static int verbose;

/* Value references of the variable table (src/fmi/variables.rs). */
enum {
    VR_MASS = 0,
    VR_STEP_LENGTH = 1,
    VR_PEAK_SPEED = 7,
    VR_SPEED_DIP = 8,
    VR_DECK_LENGTH = 11,
    VR_INTERACTION = 21,
    VR_FIRST_REAL_OUTPUT = 22,
    VR_LAST_REAL_OUTPUT = 44,
    VR_STEP_INDEX = 45,
    VR_ON_DECK = 46,
    VR_WALKING = 47,
    VR_ACCEPTED = 48,
    VR_COUNT = 50
};
#define N_REAL_OUTPUTS (VR_LAST_REAL_OUTPUT - VR_FIRST_REAL_OUTPUT + 1)

/* What one instance's logger saw. */
typedef struct {
    const char *name;
    int messages;
    int errors;
    int failures;
    char last[2048]; /* the text of the last message, as printf formats it */
} Run;

static void logger(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String format, ...) {
    Run *run = environment;
    char *text = run->last;
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof run->last, format, args);
    va_end(args);
    run->messages++;
    if (status == fmi2Error) {
        run->errors++;
    }
    if (verbose) {
        fprintf(stderr, "[%s] %s %d: %s\n", instance ? instance : "?", category, (int)status,
                text);
    }
}

#define EXPECT(run, call, expected)                                                           \
    do {                                                                                       \
        fmi2Status got_ = (call);                                                              \
        if (got_ != (expected)) {                                                              \
            fprintf(stderr, "%s:%d [%s]: %s gave %d, expected %d\n", __FILE__, __LINE__,      \
                    (run)->name, #call, (int)got_, (int)(expected));                           \
            (run)->failures++;                                                                 \
        }                                                                                      \
    } while (0)

#define CHECK(run, condition)                                                                 \
    do {                                                                                       \
        if (!(condition)) {                                                                    \
            fprintf(stderr, "%s:%d [%s]: %s does not hold\n", __FILE__, __LINE__, (run)->name, \
                    #condition);                                                               \
            (run)->failures++;                                                                 \
        }                                                                                      \
    } while (0)

/* Reads every output; all Real outputs finite when `finite`. */
static void read_outputs(Run *run, fmi2Component c, int finite) {
    fmi2ValueReference vr[N_REAL_OUTPUTS];
    fmi2Real real[N_REAL_OUTPUTS];
    for (int i = 0; i < N_REAL_OUTPUTS; i++) {
        vr[i] = VR_FIRST_REAL_OUTPUT + i;
    }
    EXPECT(run, fmi.GetReal(c, vr, N_REAL_OUTPUTS, real), fmi2OK);
    if (finite) {
        for (int i = 0; i < N_REAL_OUTPUTS; i++) {
            CHECK(run, isfinite(real[i]));
        }
    }
    const fmi2ValueReference ints[] = {VR_STEP_INDEX, VR_ACCEPTED};
    fmi2Integer integer[2];
    EXPECT(run, fmi.GetInteger(c, ints, 2, integer), fmi2OK);
    const fmi2ValueReference flags[] = {VR_ON_DECK, VR_WALKING, VR_INTERACTION};
    fmi2Boolean flag[3];
    EXPECT(run, fmi.GetBoolean(c, flags, 3, flag), fmi2OK);
}

/* `n` steps of `h` from `*t`, reading every output and a derivative. */
static void steps(Run *run, fmi2Component c, double *t, int n, double h) {
    const fmi2ValueReference eta = VR_FIRST_REAL_OUTPUT;
    const fmi2Integer order = 1;
    fmi2Real derivative;
    for (int k = 0; k < n; k++) {
        EXPECT(run, fmi.DoStep(c, *t, h, fmi2True), fmi2OK);
        *t += h;
        read_outputs(run, c, 1);
        EXPECT(run, fmi.GetRealOutputDerivatives(c, &eta, 1, &order, &derivative), fmi2OK);
    }
}

/* Serialized bytes of `state`, in a buffer of exactly their size. */
static fmi2Byte *serialize(Run *run, fmi2Component c, fmi2FMUstate state, size_t *size) {
    EXPECT(run, fmi.SerializedFMUstateSize(c, state, size), fmi2OK);
    fmi2Byte *bytes = malloc(*size);
    EXPECT(run, fmi.SerializeFMUstate(c, state, bytes, *size), fmi2OK);
    return bytes;
}

/* Everything a saved state can go through, bad bytes included. */
static void fmu_states(Run *run, fmi2Component c, double *t) {
    fmi2FMUstate saved = NULL, copy = NULL;
    EXPECT(run, fmi.GetFMUstate(c, &saved), fmi2OK);
    double t_saved = *t;
    size_t size = 0;
    fmi2Byte *bytes = serialize(run, c, saved, &size);
    steps(run, c, t, 50, 0.02);

    /* Every truncation, each in an allocation of exactly its length, so
     * that a read past the end is an invalid read. */
    for (size_t n = 0; n < size; n++) {
        fmi2Byte *part = malloc(n ? n : 1);
        memcpy(part, bytes, n);
        fmi2FMUstate none = NULL;
        EXPECT(run, fmi.DeSerializeFMUstate(c, part, n, &none), fmi2Error);
        CHECK(run, none == NULL);
        free(part);
    }
    /* Random bytes, and valid bytes with a random rest. */
    unsigned seed = 12345;
    for (int i = 0; i < 200; i++) {
        size_t n = (size_t)(rand_r(&seed) % (int)(2 * size));
        size_t keep = (size_t)(rand_r(&seed) % (int)size);
        fmi2Byte *forged = malloc(n ? n : 1);
        for (size_t j = 0; j < n; j++) {
            forged[j] = (i % 2 && j < keep) ? bytes[j] : (fmi2Byte)rand_r(&seed);
        }
        fmi2FMUstate none = NULL;
        fmi2Status status = fmi.DeSerializeFMUstate(c, forged, n, &none);
        CHECK(run, status == fmi2Error || status == fmi2OK);
        if (none) {
            EXPECT(run, fmi.FreeFMUstate(c, &none), fmi2OK);
        }
        free(forged);
    }
    /* The whole, into a new state and into an existing one. */
    EXPECT(run, fmi.DeSerializeFMUstate(c, bytes, size, &copy), fmi2OK);
    EXPECT(run, fmi.DeSerializeFMUstate(c, bytes, size, &copy), fmi2OK);
    EXPECT(run, fmi.SetFMUstate(c, copy), fmi2OK);
    *t = t_saved;
    steps(run, c, t, 50, 0.02);
    /* Updating a saved state in place, then back to it. */
    EXPECT(run, fmi.GetFMUstate(c, &saved), fmi2OK);
    t_saved = *t;
    steps(run, c, t, 10, 0.02);
    EXPECT(run, fmi.SetFMUstate(c, saved), fmi2OK);
    *t = t_saved;
    /* A buffer too small, a NULL state. */
    EXPECT(run, fmi.SerializeFMUstate(c, saved, bytes, size / 2), fmi2Error);
    EXPECT(run, fmi.SetFMUstate(c, NULL), fmi2Error);
    fmi2FMUstate stale = saved;
    EXPECT(run, fmi.FreeFMUstate(c, &saved), fmi2OK);
    EXPECT(run, fmi.FreeFMUstate(c, &copy), fmi2OK);
    CHECK(run, saved == NULL && copy == NULL);
    EXPECT(run, fmi.FreeFMUstate(c, &copy), fmi2OK);

    /* A freed state: refused without reading the freed memory (valgrind
     * would report an invalid read), and the instance goes on. */
    EXPECT(run, fmi.SetFMUstate(c, stale), fmi2Error);
    CHECK(run, strstr(run->last, "fmi2SetFMUstate: FMUstate 0x") == run->last);
    EXPECT(run, fmi.SerializedFMUstateSize(c, stale, &size), fmi2Error);
    EXPECT(run, fmi.SerializeFMUstate(c, stale, bytes, size), fmi2Error);
    fmi2FMUstate slot = stale;
    EXPECT(run, fmi.GetFMUstate(c, &slot), fmi2Error);
    EXPECT(run, fmi.DeSerializeFMUstate(c, bytes, size, &slot), fmi2Error);
    EXPECT(run, fmi.FreeFMUstate(c, &slot), fmi2Error);
    CHECK(run, slot == stale);
    free(bytes);
    steps(run, c, t, 5, 0.02);
}

/* Refused arguments: fmi2Error, and the instance goes on. */
static void refusals(Run *run, fmi2Component c, double t) {
    const fmi2ValueReference mass = VR_MASS, unknown = VR_COUNT + 7, index = VR_STEP_INDEX;
    const fmi2Real nan = NAN, inf = INFINITY, negative = -1.0;
    fmi2Real real[4];
    fmi2Integer integer[4];
    fmi2String text[4];
    EXPECT(run, fmi.SetReal(c, &mass, 1, &nan), fmi2Error);
    EXPECT(run, fmi.SetReal(c, &mass, 1, &inf), fmi2Error);
    EXPECT(run, fmi.SetReal(c, &mass, 1, &negative), fmi2Error);
    const fmi2ValueReference deck = VR_DECK_LENGTH;
    const fmi2Real length = 30.0;
    EXPECT(run, fmi.SetReal(c, &deck, 1, &length), fmi2Error); /* fixed parameter */
    EXPECT(run, fmi.SetReal(c, &unknown, 1, &length), fmi2Error);
    EXPECT(run, fmi.GetReal(c, &unknown, 1, real), fmi2Error);
    EXPECT(run, fmi.GetReal(c, &index, 1, real), fmi2Error);
    EXPECT(run, fmi.GetInteger(c, &mass, 1, integer), fmi2Error);
    EXPECT(run, fmi.GetString(c, &mass, 1, text), fmi2Error);
    EXPECT(run, fmi.GetReal(c, NULL, 3, real), fmi2Error);
    EXPECT(run, fmi.GetReal(c, &mass, 1, NULL), fmi2Error);
    EXPECT(run, fmi.SetReal(c, &mass, 1, NULL), fmi2Error);
    EXPECT(run, fmi.SetDebugLogging(c, fmi2True, 2, NULL), fmi2Error);
    EXPECT(run, fmi.GetFMUstate(c, NULL), fmi2Error);
    EXPECT(run, fmi.DeSerializeFMUstate(c, NULL, 100, NULL), fmi2Error);
    EXPECT(run, fmi.DoStep(c, t, 0.0, fmi2True), fmi2Error);
    EXPECT(run, fmi.DoStep(c, t, -0.1, fmi2True), fmi2Error);
    EXPECT(run, fmi.DoStep(c, t, NAN, fmi2True), fmi2Error);
    EXPECT(run, fmi.DoStep(c, t, 1e300, fmi2True), fmi2Error);
    EXPECT(run, fmi.DoStep(c, t + 1.0, 0.1, fmi2True), fmi2Error);
    EXPECT(run, fmi.DoStep(c, NAN, 0.1, fmi2True), fmi2Error);
    /* Not a gait: v0 below the speed dip. */
    const fmi2ValueReference speed = VR_PEAK_SPEED;
    const fmi2Real slow = 0.1;
    EXPECT(run, fmi.SetReal(c, &speed, 1, &slow), fmi2Error);
    /* A gait set as a whole. */
    const fmi2ValueReference gait[] = {VR_PEAK_SPEED, VR_SPEED_DIP, VR_STEP_LENGTH};
    const fmi2Real fast[] = {2.0, 0.5, 0.9};
    EXPECT(run, fmi.SetReal(c, gait, 3, fast), fmi2OK);
    fmi2Real now = NAN;
    EXPECT(run, fmi.GetRealStatus(c, fmi2LastSuccessfulTime, &now), fmi2OK);
    CHECK(run, now == t);
}

/* One instance's whole life, twice (the second time after fmi2Reset). */
static void *life(void *argument) {
    Run *run = argument;
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, run};
    const fmi2String categories[] = {"logStatusError", "logAll"};

    /* Refused instantiations; the refused GUID, printf directives and all,
     * comes back as it was given. */
    CHECK(run, fmi.Instantiate(run->name, fmi2CoSimulation, "{not-the-guid}", NULL, &callbacks,
                               fmi2False, fmi2True) == NULL);
    CHECK(run, fmi.Instantiate(run->name, fmi2CoSimulation, "{50% %s %% %n %d}", NULL,
                               &callbacks, fmi2False, fmi2True) == NULL);
    CHECK(run, strstr(run->last, "GUID \"{50% %s %% %n %d}\" does not match") != NULL);
    CHECK(run, fmi.Instantiate(run->name, fmi2ModelExchange, guid, NULL, &callbacks, fmi2False,
                               fmi2True) == NULL);
    CHECK(run, fmi.Instantiate(run->name, fmi2CoSimulation, guid, NULL, NULL, fmi2False,
                               fmi2True) == NULL);

    fmi2Component c = fmi.Instantiate(run->name, fmi2CoSimulation, guid,
                                      "file:///tmp/hsi-walker/resources", &callbacks, fmi2False,
                                      fmi2True);
    CHECK(run, c != NULL);
    if (!c) {
        return NULL;
    }
    EXPECT(run, fmi.SetDebugLogging(c, fmi2True, 2, categories), fmi2OK);
    /* Not allowed yet: Error, then back through fmi2Reset. */
    EXPECT(run, fmi.DoStep(c, 0.0, 0.1, fmi2True), fmi2Error);
    EXPECT(run, fmi.Reset(c), fmi2OK);

    for (int round = 0; round < 2; round++) {
        double t = 0.0;
        const fmi2ValueReference mass = VR_MASS;
        const fmi2Real heavy = 1e300, normal = 85.0;
        EXPECT(run, fmi.SetupExperiment(c, fmi2True, 1e-8, 0.0, fmi2True, 100.0), fmi2OK);
        EXPECT(run, fmi.EnterInitializationMode(c), fmi2OK);
        EXPECT(run, fmi.SetReal(c, &mass, 1, &normal), fmi2OK);
        const fmi2ValueReference interaction = VR_INTERACTION;
        const fmi2Boolean on = fmi2True;
        EXPECT(run, fmi.SetBoolean(c, &interaction, 1, &on), fmi2OK);
        read_outputs(run, c, 1);
        EXPECT(run, fmi.ExitInitializationMode(c), fmi2OK);
        steps(run, c, &t, 400, 0.01);
        refusals(run, c, t);
        steps(run, c, &t, 200, 0.05);
        fmu_states(run, c, &t);

        /* A call no state allows: Error; back through a state saved before. */
        fmi2FMUstate before = NULL;
        EXPECT(run, fmi.GetFMUstate(c, &before), fmi2OK);
        const double t_before = t;
        EXPECT(run, fmi.CancelStep(c), fmi2Error);
        EXPECT(run, fmi.SetTime(c, t), fmi2Error);
        EXPECT(run, fmi.DoStep(c, t, 0.1, fmi2True), fmi2Error);
        EXPECT(run, fmi.SetFMUstate(c, before), fmi2OK);
        steps(run, c, &t, 20, 0.05);
        const double t_failing = t;

        /* An integration that fails: Error, values still readable, its
         * state saved and serialized, then back to the state before. */
        EXPECT(run, fmi.SetReal(c, &mass, 1, &heavy), fmi2OK);
        EXPECT(run, fmi.DoStep(c, t, 0.5, fmi2True), fmi2Error);
        read_outputs(run, c, 0);
        fmi2FMUstate failed = NULL;
        EXPECT(run, fmi.GetFMUstate(c, &failed), fmi2OK);
        size_t size = 0;
        free(serialize(run, c, failed, &size));
        EXPECT(run, fmi.FreeFMUstate(c, &failed), fmi2OK);
        EXPECT(run, fmi.SetFMUstate(c, before), fmi2OK);
        EXPECT(run, fmi.FreeFMUstate(c, &before), fmi2OK);
        t = t_before;
        steps(run, c, &t, 20, 0.05);
        CHECK(run, t == t_failing);

        EXPECT(run, fmi.Terminate(c), fmi2OK);
        read_outputs(run, c, 1);
        EXPECT(run, fmi.DoStep(c, t, 0.1, fmi2True), fmi2Error);
        EXPECT(run, fmi.Reset(c), fmi2OK);
    }
    /* States never freed by the importer are freed with the instance. */
    fmi2FMUstate left = NULL, restored = NULL;
    EXPECT(run, fmi.GetFMUstate(c, &left), fmi2OK);
    size_t size = 0;
    fmi2Byte *bytes = serialize(run, c, left, &size);
    EXPECT(run, fmi.DeSerializeFMUstate(c, bytes, size, &restored), fmi2OK);
    free(bytes);
    fmi.FreeInstance(c);
    return NULL;
}

#define LOAD(name)                                                                            \
    do {                                                                                       \
        *(void **)(&fmi.name) = dlsym(library, "fmi2" #name);                                  \
        if (!fmi.name) {                                                                       \
            fprintf(stderr, "fmi2" #name " not found: %s\n", dlerror());                       \
            return 2;                                                                          \
        }                                                                                      \
    } while (0)

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s LIBRARY GUID\n", argv[0]);
        return 2;
    }
    guid = argv[2];
    verbose = getenv("MEMCHECK_VERBOSE") != NULL;
    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!library) {
        fprintf(stderr, "cannot load %s: %s\n", argv[1], dlerror());
        return 2;
    }
    LOAD(Instantiate);
    LOAD(FreeInstance);
    LOAD(SetDebugLogging);
    LOAD(SetupExperiment);
    LOAD(EnterInitializationMode);
    LOAD(ExitInitializationMode);
    LOAD(Terminate);
    LOAD(Reset);
    LOAD(GetReal);
    LOAD(GetInteger);
    LOAD(GetBoolean);
    LOAD(GetString);
    LOAD(SetReal);
    LOAD(SetBoolean);
    LOAD(GetFMUstate);
    LOAD(SetFMUstate);
    LOAD(FreeFMUstate);
    LOAD(SerializedFMUstateSize);
    LOAD(SerializeFMUstate);
    LOAD(DeSerializeFMUstate);
    LOAD(GetRealOutputDerivatives);
    LOAD(DoStep);
    LOAD(CancelStep);
    LOAD(GetRealStatus);
    LOAD(SetTime);

    fmi.FreeInstance(NULL);
    Run runs[2] = {{"walker one", 0, 0, 0, ""}, {"walker two", 0, 0, 0, ""}};
    pthread_t threads[2];
    for (int i = 0; i < 2; i++) {
        pthread_create(&threads[i], NULL, life, &runs[i]);
    }
    int failures = 0;
    for (int i = 0; i < 2; i++) {
        pthread_join(threads[i], NULL);
        failures += runs[i].failures;
        printf("%s: %d messages, %d errors reported, %d unexpected results\n", runs[i].name,
               runs[i].messages, runs[i].errors, runs[i].failures);
    }
    /* The library stays loaded: unloading a Rust library with thread-local
     * destructors registered is not supported. Its memory is reachable, not
     * lost. */
    return failures ? 1 : 0;
}
