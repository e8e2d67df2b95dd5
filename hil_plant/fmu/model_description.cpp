#include "hil_plant/fmu/model_description.hpp"

#include <expat.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>

namespace hil::fmu {
namespace {

struct NameOf {
  const char* name;
  int value;
};

constexpr NameOf kCausalities[] = {
    {"parameter", static_cast<int>(Causality::kParameter)},
    {"calculatedParameter", static_cast<int>(Causality::kCalculatedParameter)},
    {"input", static_cast<int>(Causality::kInput)},
    {"output", static_cast<int>(Causality::kOutput)},
    {"local", static_cast<int>(Causality::kLocal)},
    {"independent", static_cast<int>(Causality::kIndependent)},
};
constexpr NameOf kVariabilities[] = {
    {"constant", static_cast<int>(Variability::kConstant)},
    {"fixed", static_cast<int>(Variability::kFixed)},
    {"tunable", static_cast<int>(Variability::kTunable)},
    {"discrete", static_cast<int>(Variability::kDiscrete)},
    {"continuous", static_cast<int>(Variability::kContinuous)},
};
constexpr NameOf kTypes[] = {
    {"Real", static_cast<int>(VarType::kReal)},
    {"Integer", static_cast<int>(VarType::kInteger)},
    {"Boolean", static_cast<int>(VarType::kBoolean)},
    {"String", static_cast<int>(VarType::kString)},
    {"Enumeration", static_cast<int>(VarType::kEnumeration)},
};

template <std::size_t N>
int Lookup(const NameOf (&table)[N], const char* name) {
  for (const NameOf& e : table) {
    if (std::strcmp(e.name, name) == 0) return e.value;
  }
  return -1;
}

template <std::size_t N>
const char* NameIn(const NameOf (&table)[N], int value) {
  for (const NameOf& e : table) {
    if (e.value == value) return e.name;
  }
  return "?";
}

const char* Attr(const XML_Char** attrs, const char* name) {
  for (int i = 0; attrs[i] != nullptr; i += 2) {
    if (std::strcmp(attrs[i], name) == 0) return attrs[i + 1];
  }
  return nullptr;
}

// A finite number, the whole text consumed.
bool ParseNumber(const char* text, double& out) {
  if (text == nullptr || *text == '\0') return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (*end != '\0' || errno == ERANGE || !std::isfinite(v)) return false;
  out = v;
  return true;
}

// The parse state the expat callbacks share.
struct Parser {
  XML_Parser xml = nullptr;
  std::string file;
  ModelDescription md;
  std::optional<host::Error> error;
  int depth = 0;
  bool seen_root = false;
  bool in_variables = false;
  bool in_variable = false;
  bool variable_typed = false;
  std::set<std::string> names;

  int Line() const { return static_cast<int>(XML_GetCurrentLineNumber(xml)); }
  void Fail(const std::string& key, const std::string& reason) {
    if (error) return;
    error = host::Error{file + ":" + std::to_string(Line()), key, reason};
    XML_StopParser(xml, XML_FALSE);
  }
  void Root(const XML_Char** attrs);
  void CoSimulation(const XML_Char** attrs);
  void DefaultExperiment(const XML_Char** attrs);
  void ScalarVariable(const XML_Char** attrs);
  void TypeElement(const char* name, const XML_Char** attrs);
  void EndVariable();
};

void Parser::Root(const XML_Char** attrs) {
  seen_root = true;
  const char* version = Attr(attrs, "fmiVersion");
  if (version == nullptr) return Fail("fmiModelDescription", "no fmiVersion attribute");
  md.fmi_version = version;
  if (md.fmi_version.rfind("2.", 0) != 0) {
    return Fail("fmiVersion", "'" + md.fmi_version +
                                  "': this importer reads FMI 2.0 FMUs only (fmiVersion 2.x)");
  }
  const char* name = Attr(attrs, "modelName");
  const char* guid = Attr(attrs, "guid");
  if (name == nullptr || guid == nullptr) {
    return Fail("fmiModelDescription", "modelName and guid are required attributes");
  }
  md.model_name = name;
  md.guid = guid;
}

void Parser::CoSimulation(const XML_Char** attrs) {
  const char* id = Attr(attrs, "modelIdentifier");
  if (id == nullptr || *id == '\0') return Fail("CoSimulation", "no modelIdentifier");
  if (std::strpbrk(id, "/\\") != nullptr || std::strcmp(id, "..") == 0 ||
      std::strcmp(id, ".") == 0) {
    return Fail("CoSimulation.modelIdentifier", std::string("'") + id + "': not a file name");
  }
  md.model_identifier = id;
  const char* variable = Attr(attrs, "canHandleVariableCommunicationStepSize");
  md.can_handle_variable_step = variable != nullptr && std::strcmp(variable, "true") == 0;
}

void Parser::DefaultExperiment(const XML_Char** attrs) {
  const struct {
    const char* key;
    std::optional<double>* out;
  } keys[] = {{"startTime", &md.default_start_s},
              {"stopTime", &md.default_stop_s},
              {"stepSize", &md.default_step_s}};
  for (const auto& k : keys) {
    const char* text = Attr(attrs, k.key);
    if (text == nullptr) continue;
    double v = 0;
    if (!ParseNumber(text, v)) {
      return Fail(std::string("DefaultExperiment.") + k.key,
                  std::string("'") + text + "': not a finite number");
    }
    *k.out = v;
  }
}

void Parser::ScalarVariable(const XML_Char** attrs) {
  in_variable = false;  // true only once the variable is in md.variables
  variable_typed = false;
  Variable v;
  v.line = Line();
  const char* name = Attr(attrs, "name");
  const char* vr = Attr(attrs, "valueReference");
  if (name == nullptr || *name == '\0') return Fail("ScalarVariable", "no name");
  const std::string key = std::string("ScalarVariable '") + name + "'";
  double ref = 0;
  if (vr == nullptr || !ParseNumber(vr, ref) || ref < 0 || ref > 4294967295.0 ||
      ref != std::floor(ref)) {
    return Fail(key, "valueReference missing or not an unsigned integer");
  }
  if (!names.insert(name).second) return Fail(key, "a second variable of this name");
  v.name = name;
  v.value_reference = static_cast<uint32_t>(ref);
  const char* causality = Attr(attrs, "causality");
  const int c = causality ? Lookup(kCausalities, causality) : static_cast<int>(Causality::kLocal);
  if (c < 0) return Fail(key + ".causality", std::string("'") + causality + "': unknown");
  v.causality = static_cast<Causality>(c);
  const char* variability = Attr(attrs, "variability");
  const int va =
      variability ? Lookup(kVariabilities, variability) : static_cast<int>(Variability::kContinuous);
  if (va < 0) return Fail(key + ".variability", std::string("'") + variability + "': unknown");
  v.variability = static_cast<Variability>(va);
  md.variables.push_back(std::move(v));
  in_variable = true;
}

void Parser::TypeElement(const char* name, const XML_Char** attrs) {
  const int t = Lookup(kTypes, name);
  if (t < 0 || variable_typed || error || md.variables.empty()) return;  // e.g. <Annotations>
  variable_typed = true;
  Variable& v = md.variables.back();
  v.type = static_cast<VarType>(t);
  const char* start = Attr(attrs, "start");
  if (start == nullptr || v.type == VarType::kString) return;
  double value = 0;
  if (v.type == VarType::kBoolean) {
    if (std::strcmp(start, "true") == 0 || std::strcmp(start, "1") == 0) {
      value = 1;
    } else if (std::strcmp(start, "false") != 0 && std::strcmp(start, "0") != 0) {
      return Fail("ScalarVariable '" + v.name + "'.start", std::string("'") + start +
                                                              "': not a boolean");
    }
  } else if (!ParseNumber(start, value)) {
    return Fail("ScalarVariable '" + v.name + "'.start",
                std::string("'") + start + "': not a finite number");
  }
  v.start = value;
}

void Parser::EndVariable() {
  in_variable = false;
  if (error || md.variables.empty()) return;  // already refused (expat may still call us)
  if (!variable_typed) {
    Fail("ScalarVariable '" + md.variables.back().name + "'",
         "no type element (Real, Integer, Boolean, String or Enumeration)");
  }
}

void XMLCALL OnStart(void* data, const XML_Char* name, const XML_Char** attrs) {
  auto& p = *static_cast<Parser*>(data);
  ++p.depth;
  if (p.depth == 1) {
    if (std::strcmp(name, "fmiModelDescription") != 0) {
      return p.Fail(name, "the root element is not fmiModelDescription");
    }
    return p.Root(attrs);
  }
  if (p.depth == 2) {
    p.in_variables = std::strcmp(name, "ModelVariables") == 0;
    if (std::strcmp(name, "CoSimulation") == 0) p.CoSimulation(attrs);
    if (std::strcmp(name, "DefaultExperiment") == 0) p.DefaultExperiment(attrs);
    return;
  }
  if (p.depth == 3 && p.in_variables && std::strcmp(name, "ScalarVariable") == 0) {
    return p.ScalarVariable(attrs);
  }
  if (p.depth == 4 && p.in_variable) p.TypeElement(name, attrs);
}

void XMLCALL OnEnd(void* data, const XML_Char* /*name*/) {
  auto& p = *static_cast<Parser*>(data);
  if (p.depth == 3 && p.in_variable) p.EndVariable();
  if (p.depth == 2) p.in_variables = false;
  --p.depth;
}

}  // namespace

const char* ToString(Causality c) { return NameIn(kCausalities, static_cast<int>(c)); }
const char* ToString(VarType t) { return NameIn(kTypes, static_cast<int>(t)); }

const Variable* ModelDescription::Find(const std::string& name) const {
  for (const Variable& v : variables) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

host::Result<ModelDescription> ParseModelDescription(const std::string& xml,
                                                     const std::string& file) {
  Parser p;
  p.file = file;
  p.xml = XML_ParserCreate(nullptr);
  if (p.xml == nullptr) return host::Result<ModelDescription>::Fail({file, "", "out of memory"});
  XML_SetUserData(p.xml, &p);
  XML_SetElementHandler(p.xml, OnStart, OnEnd);
  const XML_Status status =
      XML_Parse(p.xml, xml.data(), static_cast<int>(xml.size()), XML_TRUE);
  if (status == XML_STATUS_ERROR && !p.error) {
    p.error = host::Error{file + ":" + std::to_string(p.Line()), "",
                          std::string("not well-formed XML: ") +
                              XML_ErrorString(XML_GetErrorCode(p.xml))};
  }
  XML_ParserFree(p.xml);
  p.xml = nullptr;
  if (p.error) return host::Result<ModelDescription>::Fail(*p.error);
  if (!p.seen_root) return host::Result<ModelDescription>::Fail({file, "", "no root element"});
  if (p.md.model_identifier.empty()) {
    return host::Result<ModelDescription>::Fail(
        {file, "CoSimulation",
         "the FMU has no co-simulation interface (a Model Exchange FMU needs a solver; the "
         "bench imports co-simulation FMUs)"});
  }
  return host::Result<ModelDescription>::Ok(std::move(p.md));
}

}  // namespace hil::fmu
