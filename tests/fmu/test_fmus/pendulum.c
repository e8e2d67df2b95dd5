/* A small FMI 2.0 co-simulation FMU written for the tests: a damped pendulum
 *   m x'' + b x' + mgl sin(x) = tau
 * integrated by semi-implicit Euler in fixed internal steps of at most
 * max_step_s. Knobs that make it misbehave on purpose: fail_at_s (fmi2DoStep
 * returns fmi2Error from that time on), nan_at_s (the outputs turn NaN),
 * warn_at_s (fmi2DoStep returns fmi2Warning and logs why). Negative: never.
 * Built without fmi2DoStep when HIL_TEST_OMIT_DO_STEP is defined (a binary
 * that lacks a function). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hil_plant/fmu/fmi2_api.h"

#define EXPORT __attribute__((visibility("default")))

enum { kTau, kX, kV, kM, kB, kMgl, kX0, kFailAt, kNanAt, kWarnAt, kMaxStep, kCount };

typedef struct {
  double r[kCount];
  double t;
  fmi2CallbackFunctions cb;
  char name[64];
} Pendulum;

static const double kDefaults[kCount] = {0, 0, 0, 0.0495, 0.093, 1.61865, 0, -1, -1, -1, 1e-4};

EXPORT const char* fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char* fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions* cb,
                                     fmi2Boolean visible, fmi2Boolean logging) {
  (void)resources;
  (void)visible;
  (void)logging;
  if (type != fmi2CoSimulation || guid == NULL || strcmp(guid, "{hil-test-pendulum}") != 0) {
    return NULL;
  }
  Pendulum* p = (Pendulum*)calloc(1, sizeof *p);
  if (p == NULL) return NULL;
  memcpy(p->r, kDefaults, sizeof kDefaults);
  if (cb != NULL) p->cb = *cb;
  strncpy(p->name, name ? name : "", sizeof p->name - 1);
  return p;
}

EXPORT void fmi2FreeInstance(fmi2Component c) { free(c); }
EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                      const fmi2String cats[]) {
  (void)c;
  (void)on;
  (void)n;
  (void)cats;
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean td, fmi2Real tol,
                                      fmi2Real start, fmi2Boolean sd, fmi2Real stop) {
  (void)td;
  (void)tol;
  (void)sd;
  (void)stop;
  ((Pendulum*)c)->t = start;
  return fmi2OK;
}
EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  (void)c;
  return fmi2OK;
}
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  Pendulum* p = (Pendulum*)c;
  p->r[kX] = p->r[kX0];
  p->r[kV] = 0;
  return fmi2OK;
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
  (void)c;
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              fmi2Real v[]) {
  Pendulum* p = (Pendulum*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] >= kCount) return fmi2Error;
    v[i] = p->r[vr[i]];
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              const fmi2Real v[]) {
  Pendulum* p = (Pendulum*)c;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] >= kCount || vr[i] == kX || vr[i] == kV) return fmi2Error;
    p->r[vr[i]] = v[i];
  }
  return fmi2OK;
}
EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Integer v[]) {
  (void)c;
  (void)vr;
  (void)v;
  return n == 0 ? fmi2OK : fmi2Error;
}
EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Integer v[]) {
  (void)c;
  (void)vr;
  (void)v;
  return n == 0 ? fmi2OK : fmi2Error;
}
EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Boolean v[]) {
  (void)c;
  (void)vr;
  (void)v;
  return n == 0 ? fmi2OK : fmi2Error;
}
EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Boolean v[]) {
  (void)c;
  (void)vr;
  (void)v;
  return n == 0 ? fmi2OK : fmi2Error;
}

static int Reached(double t, double at) { return at >= 0 && t >= at; }

#ifndef HIL_TEST_OMIT_DO_STEP
EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
  (void)no_prior;
  Pendulum* p = (Pendulum*)c;
  double* r = p->r;
  if (Reached(t, r[kFailAt])) {
    if (p->cb.logger) p->cb.logger(p->cb.componentEnvironment, p->name, fmi2Error, "logStatusError",
                                   "fail_at_s reached at t = %g s", t);
    return fmi2Error;
  }
  int n = (int)ceil(h / r[kMaxStep] - 1e-9);
  if (n < 1) n = 1;
  const double dt = h / n;
  for (int i = 0; i < n; ++i) {
    const double a = (r[kTau] - r[kB] * r[kV] - r[kMgl] * sin(r[kX])) / r[kM];
    r[kV] += dt * a;
    r[kX] += dt * r[kV];
  }
  p->t = t + h;
  if (Reached(p->t, r[kNanAt])) r[kX] = r[kV] = NAN;
  if (Reached(t, r[kWarnAt])) {
    if (p->cb.logger) p->cb.logger(p->cb.componentEnvironment, p->name, fmi2Warning, "logStatusWarning",
                                   "warn_at_s reached at t = %g s", t);
    return fmi2Warning;
  }
  return fmi2OK;
}
#endif
