#include "hil_plant/fmu/fmu_instance.hpp"

#include <dlfcn.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace hil::fmu {

struct FmuInstance::Api {
  fmi2GetVersionTYPE* get_version = nullptr;
  fmi2InstantiateTYPE* instantiate = nullptr;
  fmi2FreeInstanceTYPE* free_instance = nullptr;
  fmi2SetupExperimentTYPE* setup_experiment = nullptr;
  fmi2EnterInitializationModeTYPE* enter_initialization = nullptr;
  fmi2ExitInitializationModeTYPE* exit_initialization = nullptr;
  fmi2TerminateTYPE* terminate = nullptr;
  fmi2GetRealTYPE* get_real = nullptr;
  fmi2GetIntegerTYPE* get_integer = nullptr;
  fmi2GetBooleanTYPE* get_boolean = nullptr;
  fmi2SetRealTYPE* set_real = nullptr;
  fmi2SetIntegerTYPE* set_integer = nullptr;
  fmi2SetBooleanTYPE* set_boolean = nullptr;
  fmi2DoStepTYPE* do_step = nullptr;
};

namespace {

using LoadResult = host::Result<std::unique_ptr<FmuInstance>>;

const char* StatusName(fmi2Status s) {
  switch (s) {
    case fmi2OK:
      return "fmi2OK";
    case fmi2Warning:
      return "fmi2Warning";
    case fmi2Discard:
      return "fmi2Discard";
    case fmi2Error:
      return "fmi2Error";
    case fmi2Fatal:
      return "fmi2Fatal";
    case fmi2Pending:
      return "fmi2Pending";
  }
  return "an unknown fmi2Status";
}

template <typename F>
bool Resolve(void* library, const char* name, F*& out, std::string& missing) {
  out = reinterpret_cast<F*>(dlsym(library, name));
  if (out == nullptr) missing += std::string(missing.empty() ? "" : ", ") + name;
  return out != nullptr;
}

std::string ResolveAll(void* lib, FmuInstance::Api& a) {
  std::string missing;
  Resolve(lib, "fmi2GetVersion", a.get_version, missing);
  Resolve(lib, "fmi2Instantiate", a.instantiate, missing);
  Resolve(lib, "fmi2FreeInstance", a.free_instance, missing);
  Resolve(lib, "fmi2SetupExperiment", a.setup_experiment, missing);
  Resolve(lib, "fmi2EnterInitializationMode", a.enter_initialization, missing);
  Resolve(lib, "fmi2ExitInitializationMode", a.exit_initialization, missing);
  Resolve(lib, "fmi2Terminate", a.terminate, missing);
  Resolve(lib, "fmi2GetReal", a.get_real, missing);
  Resolve(lib, "fmi2GetInteger", a.get_integer, missing);
  Resolve(lib, "fmi2GetBoolean", a.get_boolean, missing);
  Resolve(lib, "fmi2SetReal", a.set_real, missing);
  Resolve(lib, "fmi2SetInteger", a.set_integer, missing);
  Resolve(lib, "fmi2SetBoolean", a.set_boolean, missing);
  Resolve(lib, "fmi2DoStep", a.do_step, missing);
  return missing;
}

// FMI 2.0 §2.1.5: allocateMemory returns zeroed memory (calloc semantics).
void* Allocate(size_t count, size_t size) { return std::calloc(count == 0 ? 1 : count, size); }
void Free(void* p) { std::free(p); }

}  // namespace

void FmuInstance::Logger(fmi2ComponentEnvironment env, fmi2String /*instance*/,
                         fmi2Status status, fmi2String category, fmi2String message, ...) {
  auto* self = static_cast<FmuInstance*>(env);
  char text[1024];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message ? message : "", args);
  va_end(args);
  if (self == nullptr) return;
  self->last_message_ = text;
  if (self->log_) self->log_(status, category ? category : "", text);
}

LoadResult FmuInstance::Load(const std::string& fmu_path, const std::string& instance_name,
                             LogSink log) {
  auto unpacked = UnpackedFmu::Unpack(fmu_path);
  if (!unpacked) return LoadResult::Fail(unpacked.error);
  std::unique_ptr<FmuInstance> fmu(new FmuInstance());
  fmu->path_ = fmu_path;
  fmu->log_ = std::move(log);
  fmu->unpacked_ = std::move(*unpacked.value);
  const auto xml = fmu->unpacked_->ReadText("modelDescription.xml");
  if (!xml) return LoadResult::Fail(xml.error);
  auto md = ParseModelDescription(*xml, fmu_path + "!modelDescription.xml");
  if (!md) return LoadResult::Fail(md.error);
  fmu->md_ = std::move(*md.value);
  const std::filesystem::path dir(fmu->unpacked_->dir());
  const std::string binary = "binaries/linux64/" + fmu->md_.model_identifier + ".so";
  if (!std::filesystem::exists(dir / binary)) {
    return LoadResult::Fail({fmu_path, binary, "no binary for this platform (linux64) in the FMU"});
  }
  fmu->library_ = dlopen((dir / binary).c_str(), RTLD_NOW | RTLD_LOCAL);
  if (fmu->library_ == nullptr) return LoadResult::Fail({fmu_path, binary, dlerror()});
  fmu->api_ = std::make_unique<Api>();
  const std::string missing = ResolveAll(fmu->library_, *fmu->api_);
  if (!missing.empty()) {
    return LoadResult::Fail({fmu_path, binary, "the binary does not export " + missing});
  }
  const std::string version = fmu->api_->get_version();
  if (version.rfind("2.", 0) != 0) {
    return LoadResult::Fail({fmu_path, binary, "fmi2GetVersion says '" + version + "', not 2.x"});
  }
  fmu->callbacks_ = {&FmuInstance::Logger, &Allocate, &Free, nullptr, fmu.get()};
  const std::string resources = "file://" + (dir / "resources").string();
  fmu->component_ = fmu->api_->instantiate(instance_name.c_str(), fmi2CoSimulation,
                                           fmu->md_.guid.c_str(), resources.c_str(),
                                           &fmu->callbacks_, fmi2False, fmi2False);
  if (fmu->component_ == nullptr) {
    return LoadResult::Fail({fmu_path, "fmi2Instantiate",
                             "returned NULL" + (fmu->last_message_.empty()
                                                    ? std::string()
                                                    : ": " + fmu->last_message_)});
  }
  return LoadResult::Ok(std::move(fmu));
}

FmuInstance::~FmuInstance() {
  if (component_ != nullptr && !fatal_) {
    if (initialized_ && !failed_) (void)api_->terminate(component_);
    api_->free_instance(component_);
  }
  // The library stays loaded: an FMU may have left threads or atexit handlers
  // behind, and unloading under them crashes the importer.
}

host::Result<const Variable*> FmuInstance::Require(const std::string& name,
                                                   const std::vector<Causality>& allowed) const {
  using R = host::Result<const Variable*>;
  const Variable* v = md_.Find(name);
  if (v == nullptr) return R::Fail({path_, name, "no such variable in modelDescription.xml"});
  for (Causality c : allowed) {
    if (v->causality == c) {
      if (v->type == VarType::kString) {
        return R::Fail({path_, name, "a String variable: the bench exchanges numbers only"});
      }
      return R::Ok(v);
    }
  }
  std::string wanted;
  for (Causality c : allowed) wanted += std::string(wanted.empty() ? "" : " or ") + ToString(c);
  return R::Fail({path_, name,
                  std::string("causality ") + ToString(v->causality) + ", wanted " + wanted});
}

host::Status FmuInstance::Check(fmi2Status status, const std::string& call) {
  if (status == fmi2OK) return {};
  if (status == fmi2Warning) {
    if (log_) log_(status, "importer", call + " returned fmi2Warning");
    return {};
  }
  if (status == fmi2Fatal) fatal_ = true;
  failed_ = true;
  return host::Status(host::Error{
      path_, call,
      std::string("returned ") + StatusName(status) +
          (last_message_.empty() ? std::string() : " (the FMU logged: " + last_message_ + ")")});
}

host::Status FmuInstance::Initialize(double start_s, double stop_s,
                                     const std::vector<StartValue>& starts) {
  if (auto s = Check(api_->setup_experiment(component_, fmi2False, 0.0, start_s, fmi2True, stop_s),
                     "fmi2SetupExperiment");
      !s) {
    return s;
  }
  if (auto s = Check(api_->enter_initialization(component_), "fmi2EnterInitializationMode"); !s) {
    return s;
  }
  for (const StartValue& sv : starts) {
    const Variable* v = md_.Find(sv.name);
    if (v == nullptr) return host::Status(host::Error{path_, sv.name, "no such variable"});
    if (auto s = Set(*v, sv.value); !s) return s;
  }
  if (auto s = Check(api_->exit_initialization(component_), "fmi2ExitInitializationMode"); !s) {
    return s;
  }
  initialized_ = true;
  return {};
}

host::Status FmuInstance::Set(const Variable& v, double value) {
  if (failed_) return host::Status::Fail(path_, "the FMU failed earlier");
  const fmi2ValueReference vr = v.value_reference;
  const std::string call = "setting " + v.name;
  switch (v.type) {
    case VarType::kReal:
      return Check(api_->set_real(component_, &vr, 1, &value), call);
    case VarType::kInteger:
    case VarType::kEnumeration: {
      const fmi2Integer i = static_cast<fmi2Integer>(std::lround(value));
      return Check(api_->set_integer(component_, &vr, 1, &i), call);
    }
    case VarType::kBoolean: {
      const fmi2Boolean b = value != 0.0 ? fmi2True : fmi2False;
      return Check(api_->set_boolean(component_, &vr, 1, &b), call);
    }
    case VarType::kString:
      break;
  }
  return host::Status(host::Error{path_, v.name, "a String variable cannot be set to a number"});
}

host::Result<double> FmuInstance::Get(const Variable& v) {
  using R = host::Result<double>;
  if (failed_) return R::Fail({path_, v.name, "the FMU failed earlier"});
  const fmi2ValueReference vr = v.value_reference;
  const std::string call = "getting " + v.name;
  double out = 0;
  host::Status s;
  if (v.type == VarType::kReal) {
    s = Check(api_->get_real(component_, &vr, 1, &out), call);
  } else if (v.type == VarType::kInteger || v.type == VarType::kEnumeration) {
    fmi2Integer i = 0;
    s = Check(api_->get_integer(component_, &vr, 1, &i), call);
    out = i;
  } else if (v.type == VarType::kBoolean) {
    fmi2Boolean b = 0;
    s = Check(api_->get_boolean(component_, &vr, 1, &b), call);
    out = b != 0 ? 1.0 : 0.0;
  } else {
    return R::Fail({path_, v.name, "a String variable is not a number"});
  }
  if (!s) return R::Fail(s.error());
  return R::Ok(out);
}

host::Status FmuInstance::GetReals(const fmi2ValueReference* refs, double* values, std::size_t n) {
  return Check(api_->get_real(component_, refs, n, values), "fmi2GetReal");
}

host::Status FmuInstance::SetReals(const fmi2ValueReference* refs, const double* values,
                                   std::size_t n) {
  return Check(api_->set_real(component_, refs, n, values), "fmi2SetReal");
}

host::Status FmuInstance::DoStep(double t_s, double h_s) {
  if (failed_) return host::Status::Fail(path_, "the FMU failed earlier");
  const fmi2Status status = api_->do_step(component_, t_s, h_s, fmi2True);
  if (status == fmi2OK) return {};
  char when[64];
  std::snprintf(when, sizeof when, "fmi2DoStep at t = %.9g s, h = %.9g s", t_s, h_s);
  return Check(status, when);
}

}  // namespace hil::fmu
