/* The CSTR of Bloor et al.'s control-informed RL paper as an FMI 2.0 Model Exchange FMU with
 * directional derivatives: the same equations, constants and floating-point operations as the
 * native `cstr` plant (plants/cstr/cstr.cpp), so both give the same closed-loop costs. It also
 * implements Co-Simulation (fmi2DoStep: classical Runge-Kutta, CSTR_FMU_SUBSTEPS steps per
 * communication step), which tests/plants/fmu/models packs with a <CoSimulation> description.
 *
 * The FMI 2.0 types are declared here from the standard's text (FMI 2.0.4, section 2.1), as a
 * modelling tool's generated code would include them from fmi2Functions.h. Build it into a .fmu
 * with gainsched_add_fmu() (cmake/GainschedFmu.cmake).
 *
 * Compile definitions make the broken variants the tests refuse (tests/plants/fmu/models):
 *   CSTR_FMU_GUID="..."        the GUID this binary accepts (default: the shipped XML's)
 *   CSTR_FMU_NULL_INSTANCE     fmi2Instantiate always returns NULL
 *   CSTR_FMU_ERROR_ABOVE_T=x   fmi2GetDerivatives returns fmi2Error when T > x
 *   CSTR_FMU_NAN_AFTER=t       fmi2DoStep returns fmi2OK with NaN outputs from time t on
 *   CSTR_FMU_CRASH_IN_DO_STEP  fmi2DoStep dereferences a null pointer (SIGSEGV)
 *   CSTR_FMU_EXTRA_PARAMETERS  fmi2SetReal ignores value references beyond the model's (a test's
 *                              generated parameters)
 *   CSTR_FMU_STRICT_FIXED      fmi2SetReal refuses a (fixed) parameter between
 *                              fmi2EnterInitializationMode and fmi2Reset, as FMI 2.0 allows
 *                              FMUs to (the standard lets fixed parameters be set only before)
 *   CSTR_FMU_CHECK_RESOURCES   fmi2Instantiate decodes fmuResourceLocation (a percent-encoded
 *                              file URI) and refuses to instantiate unless the folder holding
 *                              resources/ has modelDescription.xml, as FMUs reading resources do
 *
 * Every function of the FMI 2.0 API is exported (44, as the standard's fmi2Functions.h declares
 * them), so that any importer loads the binary; those whose capability flags the XML leaves false
 * (FMU state, input and output derivatives, asynchronous status) return fmi2Error.
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef void* fmi2Component;
typedef void* fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char* fmi2String;
typedef char fmi2Char;
typedef char fmi2Byte;
typedef void* fmi2FMUstate;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef struct {
  void (*logger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
  void* (*allocateMemory)(size_t, size_t);
  void (*freeMemory)(void*);
  void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
  fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;
typedef struct {
  fmi2Boolean newDiscreteStatesNeeded;
  fmi2Boolean terminateSimulation;
  fmi2Boolean nominalsOfContinuousStatesChanged;
  fmi2Boolean valuesOfContinuousStatesChanged;
  fmi2Boolean nextEventTimeDefined;
  fmi2Real nextEventTime;
} fmi2EventInfo;

#define FMI2_EXPORT __attribute__((visibility("default")))

#ifndef CSTR_FMU_SUBSTEPS
#define CSTR_FMU_SUBSTEPS 200
#endif

#ifndef CSTR_FMU_GUID
#define CSTR_FMU_GUID "{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
#endif

/* Value references: those of modelDescription.xml. */
enum { Ca, Cb, Cc, T, V, kStates };
enum { kDerivatives = 5, kTc = 10, kFin = 11, kCaf = 12, kParameters = 13 };  /* time is 24 */
enum { Tf, Fout, rho, Cp, UA, mdelH_AB, EoverR_AB, k0_AB, mdelH_BC, EoverR_BC, k0_BC, kParameterCount };
enum { kValueCount = 24 };

static const fmi2Real kStart[kValueCount] = {
    0.8, 0.0, 0.0, 327.0, 102.0,                       /* states */
    0.0, 0.0, 0.0, 0.0, 0.0,                           /* derivatives (computed) */
    302.0, 100.0, 1.0,                                 /* Tc, Fin, Caf */
    350.0, 100.0, 1000.0, 0.239, 5e4, 5e3, 8750.0, 7.2e10, 4e3, 10750.0, 8.2e10};

typedef struct {
  fmi2CallbackFunctions callbacks;
  char name[64];
  fmi2Real time;
  fmi2Real values[kValueCount];
#ifdef CSTR_FMU_STRICT_FIXED
  int initialised; /* fmi2EnterInitializationMode was called since instantiation or reset */
#endif
} Instance;

static void log_error(Instance* c, const char* message) {
  if (c->callbacks.logger)
    c->callbacks.logger(c->callbacks.componentEnvironment, c->name, fmi2Error, "logStatusError",
                        "%s", message);
}

static void derivatives(const fmi2Real* v, fmi2Real* dxdt) {
  const fmi2Real* x = v;
  const fmi2Real* p = v + kParameters;
  const double fin = v[kFin];
  const double vol = x[V];
  const double rate_ab = p[k0_AB] * exp(-p[EoverR_AB] / x[T]) * x[Ca];
  const double rate_bc = p[k0_BC] * exp(-p[EoverR_BC] / x[T]) * x[Cb];
  const double rho_cp = p[rho] * p[Cp];

  dxdt[Ca] = (fin * v[kCaf] - p[Fout] * x[Ca]) / vol - rate_ab;
  dxdt[Cb] = rate_ab - rate_bc - p[Fout] * x[Cb] / vol;
  dxdt[Cc] = rate_bc - p[Fout] * x[Cc] / vol;
  dxdt[T] = fin / vol * (p[Tf] - x[T]) + p[mdelH_AB] / rho_cp * rate_ab +
            p[mdelH_BC] / rho_cp * rate_bc + p[UA] / (vol * rho_cp) * (v[kTc] - x[T]);
  dxdt[V] = fin - p[Fout];
}

/* d(dx/dt)/d(known) for a state or an input (value reference `known`), all five rows. */
static int partials(const fmi2Real* v, fmi2ValueReference known, fmi2Real* column) {
  const fmi2Real* x = v;
  const fmi2Real* p = v + kParameters;
  const double fin = v[kFin];
  const double caf = v[kCaf];
  const double vol = x[V];
  const double temp = x[T];
  const double k_ab = p[k0_AB] * exp(-p[EoverR_AB] / temp);
  const double k_bc = p[k0_BC] * exp(-p[EoverR_BC] / temp);
  const double drate_ab_dt = k_ab * x[Ca] * p[EoverR_AB] / (temp * temp);
  const double drate_bc_dt = k_bc * x[Cb] * p[EoverR_BC] / (temp * temp);
  const double rho_cp = p[rho] * p[Cp];
  const double heat_ab = p[mdelH_AB] / rho_cp;
  const double heat_bc = p[mdelH_BC] / rho_cp;
  const double jacket = p[UA] / (vol * rho_cp);
  const double dilution = p[Fout] / vol;
  int i;
  for (i = 0; i < kStates; ++i)
    column[i] = 0.0;
  switch (known) {
    case Ca:
      column[Ca] = -dilution - k_ab;
      column[Cb] = k_ab;
      column[T] = heat_ab * k_ab;
      return 1;
    case Cb:
      column[Cb] = -k_bc - dilution;
      column[Cc] = k_bc;
      column[T] = heat_bc * k_bc;
      return 1;
    case Cc:
      column[Cc] = -dilution;
      return 1;
    case T:
      column[Ca] = -drate_ab_dt;
      column[Cb] = drate_ab_dt - drate_bc_dt;
      column[Cc] = drate_bc_dt;
      column[T] = -fin / vol + heat_ab * drate_ab_dt + heat_bc * drate_bc_dt - jacket;
      return 1;
    case V:
      column[Ca] = -(fin * caf - p[Fout] * x[Ca]) / (vol * vol);
      column[Cb] = p[Fout] * x[Cb] / (vol * vol);
      column[Cc] = p[Fout] * x[Cc] / (vol * vol);
      column[T] = -fin * (p[Tf] - temp) / (vol * vol) - jacket * (v[kTc] - temp) / vol;
      return 1;
    case kTc:
      column[T] = jacket;
      return 1;
    case kFin:
      column[Ca] = caf / vol;
      column[T] = (p[Tf] - temp) / vol;
      column[V] = 1.0;
      return 1;
    case kCaf:
      column[Ca] = fin / vol;
      return 1;
    default:
      return 0;
  }
}

#ifdef CSTR_FMU_CHECK_RESOURCES
static int hex_digit(char c) {
  return c >= '0' && c <= '9'   ? c - '0'
         : c >= 'A' && c <= 'F' ? c - 'A' + 10
         : c >= 'a' && c <= 'f' ? c - 'a' + 10
                                : -1;
}

/* True when `uri` is file:///<path>/resources (percent-decoded) and <path>/modelDescription.xml
 * exists: what an FMU that reads its resources relies on. */
static int resources_usable(const char* uri) {
  char path[4096];
  size_t n = 0;
  const char* at;
  char* slash;
  if (!uri || strncmp(uri, "file:///", 8) != 0)
    return 0;
  for (at = uri + 7; *at && n + 1 < sizeof path; ++at) {
    if (*at == '%') {
      const int high = hex_digit(at[1]), low = high < 0 ? -1 : hex_digit(at[2]);
      if (low < 0)
        return 0;
      path[n++] = (char)(high * 16 + low);
      at += 2;
    } else if (*at == '?' || *at == '#') {
      break; /* a URI's path ends there */
    } else {
      path[n++] = *at;
    }
  }
  path[n] = '\0';
  slash = strrchr(path, '/');
  if (!slash || strcmp(slash, "/resources") != 0)
    return 0;
  strcpy(slash, "/modelDescription.xml");
  return access(path, R_OK) == 0;
}
#endif

FMI2_EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions* functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn) {
  Instance* c;
  (void)visible;
  (void)loggingOn;
  if (!functions || !functions->allocateMemory)
    return NULL;
  c = (Instance*)functions->allocateMemory(1, sizeof(Instance));
  if (!c)
    return NULL;
  c->callbacks = *functions;
  strncpy(c->name, instanceName ? instanceName : "cstr", sizeof c->name - 1);
#ifdef CSTR_FMU_NULL_INSTANCE
  log_error(c, "this test FMU never instantiates");
  functions->freeMemory(c);
  return NULL;
#endif
  (void)fmuType; /* both interfaces share the model */
  if (!fmuGUID || strcmp(fmuGUID, CSTR_FMU_GUID) != 0) {
    log_error(c, "GUID mismatch: this binary is " CSTR_FMU_GUID);
    functions->freeMemory(c);
    return NULL;
  }
#ifdef CSTR_FMU_CHECK_RESOURCES
  if (!resources_usable(fmuResourceLocation)) {
    char message[5000];
    snprintf(message, sizeof message, "cannot find the FMU's folder from fmuResourceLocation '%s'",
             fmuResourceLocation ? fmuResourceLocation : "(null)");
    log_error(c, message);
    functions->freeMemory(c);
    return NULL;
  }
#else
  (void)fmuResourceLocation;
#endif
  memcpy(c->values, kStart, sizeof kStart);
#ifdef CSTR_FMU_STRICT_FIXED
  c->initialised = 0;
#endif
  return c;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
  Instance* instance = (Instance*)c;
  if (instance)
    instance->callbacks.freeMemory(instance);
}

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                           const fmi2String categories[]) {
  (void)c, (void)on, (void)n, (void)categories;
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  (void)toleranceDefined, (void)tolerance, (void)stopTimeDefined, (void)stopTime;
  ((Instance*)c)->time = startTime;
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
#ifdef CSTR_FMU_STRICT_FIXED
  ((Instance*)c)->initialised = 1;
#else
  (void)c;
#endif
  return fmi2OK;
}
FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  memcpy(((Instance*)c)->values, kStart, sizeof kStart);
#ifdef CSTR_FMU_STRICT_FIXED
  ((Instance*)c)->initialised = 0;
#endif
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   fmi2Real value[]) {
  Instance* instance = (Instance*)c;
  fmi2Real rates[kStates];
  size_t i;
  derivatives(instance->values, rates);
  for (i = 0; i < nvr; ++i) {
    if (vr[i] >= kValueCount)
      return fmi2Error;
    value[i] = vr[i] >= kDerivatives && vr[i] < kTc ? rates[vr[i] - kDerivatives]
                                                     : instance->values[vr[i]];
  }
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[]) {
  Instance* instance = (Instance*)c;
  size_t i;
  for (i = 0; i < nvr; ++i) {
#ifdef CSTR_FMU_EXTRA_PARAMETERS
    if (vr[i] >= kValueCount)
      continue; /* the test's generated parameters, which the model does not use */
#endif
    if (vr[i] >= kValueCount || (vr[i] >= kDerivatives && vr[i] < kTc)) {
      log_error(instance, "fmi2SetReal: not a settable value reference");
      return fmi2Error;
    }
#ifdef CSTR_FMU_STRICT_FIXED
    if (vr[i] >= kParameters && instance->initialised) {
      log_error(instance, "fmi2SetReal: a fixed parameter after fmi2EnterInitializationMode");
      return fmi2Error;
    }
#endif
    instance->values[vr[i]] = value[i];
  }
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Integer value[]) {
  (void)c, (void)vr, (void)value;
  return n == 0 ? fmi2OK : fmi2Error;
}
FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      fmi2Boolean value[]) {
  (void)c, (void)vr, (void)value;
  return n == 0 ? fmi2OK : fmi2Error;
}
FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                     fmi2String value[]) {
  (void)c, (void)vr, (void)value;
  return n == 0 ? fmi2OK : fmi2Error;
}
FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      const fmi2Integer value[]) {
  (void)c, (void)vr, (void)value;
  return n == 0 ? fmi2OK : fmi2Error;
}
FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                      const fmi2Boolean value[]) {
  (void)c, (void)vr, (void)value;
  return n == 0 ? fmi2OK : fmi2Error;
}
FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                     const fmi2String value[]) {
  (void)c, (void)vr, (void)value;
  return n == 0 ? fmi2OK : fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                    const fmi2ValueReference unknowns[],
                                                    size_t nUnknown,
                                                    const fmi2ValueReference knowns[],
                                                    size_t nKnown, const fmi2Real seeds[],
                                                    fmi2Real sensitivity[]) {
  Instance* instance = (Instance*)c;
  fmi2Real total[kStates] = {0.0, 0.0, 0.0, 0.0, 0.0};
  fmi2Real column[kStates];
  size_t i, k;
  for (k = 0; k < nKnown; ++k) {
    if (!partials(instance->values, knowns[k], column)) {
      log_error(instance, "fmi2GetDirectionalDerivative: a known is no state or input");
      return fmi2Error;
    }
    for (i = 0; i < kStates; ++i)
      total[i] += seeds[k] * column[i];
  }
  for (i = 0; i < nUnknown; ++i) {
    if (unknowns[i] < kDerivatives || unknowns[i] >= kTc) {
      log_error(instance, "fmi2GetDirectionalDerivative: an unknown is no state derivative");
      return fmi2Error;
    }
    sensitivity[i] = total[unknowns[i] - kDerivatives];
  }
  return fmi2OK;
}

/* Model Exchange. The model has no events: the event functions only report that. */
FMI2_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) {
  (void)c;
  memset(info, 0, sizeof *info);
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetPrior,
                                                   fmi2Boolean* enterEventMode,
                                                   fmi2Boolean* terminateSimulation) {
  (void)c, (void)noSetPrior;
  *enterEventMode = 0;
  *terminateSimulation = 0;
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
  ((Instance*)c)->time = time;
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
  Instance* instance = (Instance*)c;
  if (nx != kStates) {
    log_error(instance, "fmi2SetContinuousStates: the model has 5 states");
    return fmi2Error;
  }
  memcpy(instance->values, x, sizeof(fmi2Real) * kStates);
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  Instance* instance = (Instance*)c;
  if (nx != kStates)
    return fmi2Error;
  memcpy(x, instance->values, sizeof(fmi2Real) * kStates);
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dxdt[], size_t nx) {
  Instance* instance = (Instance*)c;
  if (nx != kStates) {
    log_error(instance, "fmi2GetDerivatives: the model has 5 states");
    return fmi2Error;
  }
#ifdef CSTR_FMU_ERROR_ABOVE_T
  if (instance->values[T] > CSTR_FMU_ERROR_ABOVE_T) {
    log_error(instance, "the reactor temperature left the model's range");
    return fmi2Error;
  }
#endif
  derivatives(instance->values, dxdt);
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real indicators[], size_t n) {
  (void)c, (void)indicators;
  return n == 0 ? fmi2OK : fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x[],
                                                         size_t nx) {
  size_t i;
  (void)c;
  for (i = 0; i < nx; ++i)
    x[i] = 1.0;
  return fmi2OK;
}

/* Co-Simulation: the FMU integrates itself over each communication step. */
FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize, fmi2Boolean noSetPrior) {
  Instance* instance = (Instance*)c;
  const double h = communicationStepSize / CSTR_FMU_SUBSTEPS;
  fmi2Real start[kStates], k1[kStates], k2[kStates], k3[kStates], k4[kStates];
  fmi2Real stage[kValueCount];
  int step, i;
  (void)noSetPrior;
#ifdef CSTR_FMU_CRASH_IN_DO_STEP
  if (currentCommunicationPoint > 0.0) {
    volatile int* volatile nowhere = (volatile int*)16; /* unmapped: a test's SIGSEGV */
    *nowhere = 1;
  }
#endif
  memcpy(stage, instance->values, sizeof stage);
  for (step = 0; step < CSTR_FMU_SUBSTEPS; ++step) {
    memcpy(start, instance->values, sizeof start);
    derivatives(instance->values, k1);
    for (i = 0; i < kStates; ++i)
      stage[i] = start[i] + 0.5 * h * k1[i];
    derivatives(stage, k2);
    for (i = 0; i < kStates; ++i)
      stage[i] = start[i] + 0.5 * h * k2[i];
    derivatives(stage, k3);
    for (i = 0; i < kStates; ++i)
      stage[i] = start[i] + h * k3[i];
    derivatives(stage, k4);
    for (i = 0; i < kStates; ++i)
      instance->values[i] = start[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  instance->time = currentCommunicationPoint + communicationStepSize;
#ifdef CSTR_FMU_NAN_AFTER
  if (instance->time >= CSTR_FMU_NAN_AFTER) {
    for (i = 0; i < kStates; ++i)
      instance->values[i] = NAN;
  }
#endif
  return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
  (void)c;
  return fmi2OK;
}

/* The rest of the FMI 2.0 API: capabilities the XML does not declare (canGetAndSetFMUstate,
 * canSerializeFMUstate, canInterpolateInputs, maxOutputDerivativeOrder, canRunAsynchronuously
 * are false), so a call is an error, said through the logger. */
static fmi2Status unsupported(fmi2Component c, const char* function) {
  Instance* instance = (Instance*)c;
  if (instance && instance->callbacks.logger)
    instance->callbacks.logger(
        instance->callbacks.componentEnvironment, instance->name, fmi2Error, "logStatusError",
        "%s is not supported by this FMU (see its capability flags)", function);
  return fmi2Error;
}

FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state) {
  (void)state;
  return unsupported(c, "fmi2GetFMUstate");
}
FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
  (void)state;
  return unsupported(c, "fmi2SetFMUstate");
}
FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state) {
  (void)state;
  return unsupported(c, "fmi2FreeFMUstate");
}
FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state,
                                                  size_t* size) {
  (void)state, (void)size;
  return unsupported(c, "fmi2SerializedFMUstateSize");
}
FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                             fmi2Byte serialized[], size_t size) {
  (void)state, (void)serialized, (void)size;
  return unsupported(c, "fmi2SerializeFMUstate");
}
FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serialized[],
                                               size_t size, fmi2FMUstate* state) {
  (void)serialized, (void)size, (void)state;
  return unsupported(c, "fmi2DeSerializeFMUstate");
}
FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t nvr, const fmi2Integer order[],
                                                   const fmi2Real value[]) {
  (void)vr, (void)nvr, (void)order, (void)value;
  return unsupported(c, "fmi2SetRealInputDerivatives");
}
FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                    size_t nvr, const fmi2Integer order[],
                                                    fmi2Real value[]) {
  (void)vr, (void)nvr, (void)order, (void)value;
  return unsupported(c, "fmi2GetRealOutputDerivatives");
}
FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status* value) {
  (void)s, (void)value;
  return unsupported(c, "fmi2GetStatus");
}
FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value) {
  (void)s, (void)value;
  return unsupported(c, "fmi2GetRealStatus");
}
FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Integer* value) {
  (void)s, (void)value;
  return unsupported(c, "fmi2GetIntegerStatus");
}
FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                            fmi2Boolean* value) {
  (void)s, (void)value;
  return unsupported(c, "fmi2GetBooleanStatus");
}
FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2String* value) {
  (void)s, (void)value;
  return unsupported(c, "fmi2GetStringStatus");
}
