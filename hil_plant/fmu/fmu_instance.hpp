// One instance of an FMI 2.0 co-simulation FMU: unpacked (UnpackedFmu), its
// modelDescription.xml read (ParseModelDescription), the platform binary
// (binaries/linux64/<modelIdentifier>.so) loaded with dlopen, every function the
// bench calls resolved, instantiated, and driven: start values, initialization,
// fmi2DoStep per communication step, values got and set by variable.
//
// Every fmi2Status is handled: fmi2OK goes on; fmi2Warning is logged and goes
// on; fmi2Discard, fmi2Error, fmi2Fatal (and fmi2Pending, which the bench
// never asks for) are an Error naming the call, the time and the FMU's last
// logged message. After fmi2Error the instance is only freed; after fmi2Fatal
// nothing more is called. The FMU's logger callback goes to a LogSink.
// HOST-ONLY.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/error/error.hpp"
#include "hil_plant/fmu/fmi2_api.h"
#include "hil_plant/fmu/fmu_archive.hpp"
#include "hil_plant/fmu/model_description.hpp"

namespace hil::fmu {

/// Where the FMU's log messages go: (status, category, message).
using LogSink = std::function<void(fmi2Status, const std::string&, const std::string&)>;

/// A start value for a variable, by name (from the command line or a scenario).
struct StartValue {
  std::string name;
  double value;
};

class FmuInstance {
 public:
  /// Unpacks, reads, loads and instantiates; errors name the FMU and the cause
  /// (no co-simulation interface, no binary for this platform, a missing
  /// function, fmi2Instantiate returning NULL).
  [[nodiscard]] static host::Result<std::unique_ptr<FmuInstance>> Load(
      const std::string& fmu_path, const std::string& instance_name, LogSink log);
  ~FmuInstance();
  FmuInstance(const FmuInstance&) = delete;
  FmuInstance& operator=(const FmuInstance&) = delete;

  [[nodiscard]] const ModelDescription& description() const { return md_; }
  [[nodiscard]] const std::string& path() const { return path_; }

  /// The variable named `name` with one of the causalities allowed, or an
  /// error naming the FMU, the variable and what it is instead.
  [[nodiscard]] host::Result<const Variable*> Require(
      const std::string& name, const std::vector<Causality>& allowed) const;

  /// fmi2SetupExperiment, fmi2EnterInitializationMode, the start values,
  /// fmi2ExitInitializationMode.
  [[nodiscard]] host::Status Initialize(double start_s, double stop_s,
                                        const std::vector<StartValue>& starts);
  /// Sets a Real, Integer (rounded) or Boolean (≠ 0) variable.
  [[nodiscard]] host::Status Set(const Variable& v, double value);
  /// Reads a Real, Integer, Boolean or Enumeration variable as a double.
  [[nodiscard]] host::Result<double> Get(const Variable& v);
  /// Two Reals in one call (the plant's position and velocity each segment).
  [[nodiscard]] host::Status GetReals(const fmi2ValueReference* refs, double* values,
                                      std::size_t n);
  [[nodiscard]] host::Status SetReals(const fmi2ValueReference* refs, const double* values,
                                      std::size_t n);
  /// One communication step [t, t + h).
  [[nodiscard]] host::Status DoStep(double t_s, double h_s);

  /// The FMU's last log message (for error reports).
  [[nodiscard]] const std::string& last_message() const { return last_message_; }

  struct Api;  // the resolved functions (fmu_instance.cpp)

 private:
  FmuInstance() = default;
  [[nodiscard]] host::Status Check(fmi2Status status, const std::string& call);
  static void Logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                     fmi2String category, fmi2String message, ...);

  std::string path_;
  std::unique_ptr<UnpackedFmu> unpacked_;
  ModelDescription md_;
  void* library_ = nullptr;
  std::unique_ptr<Api> api_;
  fmi2CallbackFunctions callbacks_{};
  fmi2Component component_ = nullptr;
  LogSink log_;
  std::string last_message_;
  bool initialized_ = false;
  bool failed_ = false;  // an fmi2Error: only fmi2FreeInstance from now on
  bool fatal_ = false;   // an fmi2Fatal: nothing from now on
};

}  // namespace hil::fmu
