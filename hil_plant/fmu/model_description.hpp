// An FMU's modelDescription.xml (FMI 2.0, chapter 2.2): what the importer
// needs of it, read with libexpat and validated: the FMI version, the
// co-simulation interface (modelIdentifier, step-size capability), the default
// experiment, and every scalar variable with its value reference, causality,
// variability, type and start value. HOST-ONLY.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/error/error.hpp"

namespace hil::fmu {

enum class Causality : uint8_t { kParameter, kCalculatedParameter, kInput, kOutput, kLocal,
                                 kIndependent };
enum class Variability : uint8_t { kConstant, kFixed, kTunable, kDiscrete, kContinuous };
enum class VarType : uint8_t { kReal, kInteger, kBoolean, kString, kEnumeration };

[[nodiscard]] const char* ToString(Causality c);
[[nodiscard]] const char* ToString(VarType t);

struct Variable {
  std::string name;
  uint32_t value_reference = 0;
  Causality causality = Causality::kLocal;
  Variability variability = Variability::kContinuous;
  VarType type = VarType::kReal;
  std::optional<double> start;  // Real, Integer, Boolean (0/1), Enumeration
  int line = 0;                 // in modelDescription.xml
};

struct ModelDescription {
  std::string fmi_version;
  std::string model_name;
  std::string guid;
  std::string model_identifier;  // of <CoSimulation>; empty: no co-simulation interface
  bool can_handle_variable_step = false;
  std::optional<double> default_start_s;
  std::optional<double> default_stop_s;
  std::optional<double> default_step_s;
  std::vector<Variable> variables;

  [[nodiscard]] const Variable* Find(const std::string& name) const;
};

/// Parses and validates the text of a modelDescription.xml; `file` names it
/// in errors (with the line where known).
[[nodiscard]] host::Result<ModelDescription> ParseModelDescription(const std::string& xml,
                                                                   const std::string& file);

}  // namespace hil::fmu
