// Writes the plant FMU's modelDescription.xml (FMI 2.0) from the variable
// table (plant_fmu_model.hpp) and the compiled-in defaults: the build runs it
// and zips the result with the binary into hil_plant.fmu.
//
//   plant_fmu_describe OUT.xml
#include <cstdio>
#include <cstring>
#include <string>

#include "hil_plant/fmu_export/plant_fmu_defaults.hpp"

namespace {

using hil::fmu_export::PlantFmuVariable;
using hil::fmu_export::VarKind;

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Number(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::string TypeElement(const PlantFmuVariable& v, double start) {
  const bool has_start = std::string(v.causality) != "output";
  const std::string start_attr =
      !has_start ? ""
      : v.kind == VarKind::kBoolean ? std::string(" start=\"") + (start != 0 ? "true" : "false") + "\""
                                    : " start=\"" + Number(start) + "\"";
  if (v.kind == VarKind::kBoolean) return "<Boolean" + start_attr + "/>";
  if (v.kind == VarKind::kInteger) return "<Integer" + start_attr + "/>";
  std::string e = "<Real" + start_attr;
  if (!v.unit.empty()) e += " unit=\"" + Escape(v.unit) + "\"";
  if (v.min > -1e308) e += " min=\"" + Number(v.min) + "\"";
  if (v.max < 1e308) e += " max=\"" + Number(v.max) + "\"";
  return e + "/>";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: plant_fmu_describe OUT.xml\n");
    return 2;
  }
  std::FILE* out = std::fopen(argv[1], "w");
  if (out == nullptr) {
    std::fprintf(stderr, "plant_fmu_describe: %s: cannot write\n", argv[1]);
    return 1;
  }
  const auto vars = hil::fmu_export::PlantFmuVariables();
  hil::fmu_export::PlantFmuState s = hil::fmu_export::DefaultState();
  std::fprintf(out,
               "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"hil_plant\"\n"
               "  guid=\"%s\"\n"
               "  description=\"The actuator of eq. (1) with the actuator output of eq. (3) "
               "(hil_bench plant emulator; defaults: scenario %s)\"\n"
               "  generationTool=\"hil_bench\" variableNamingConvention=\"flat\" "
               "numberOfEventIndicators=\"0\">\n"
               "  <CoSimulation modelIdentifier=\"%s\" canHandleVariableCommunicationStepSize=\"true\"/>\n"
               "  <DefaultExperiment startTime=\"0\" stopTime=\"%s\" stepSize=\"%s\"/>\n"
               "  <ModelVariables>\n",
               hil::fmu_export::kGuid, hil::sil_scenario::kName, hil::fmu_export::kModelIdentifier,
               Number(hil::sil_scenario::kDurationS).c_str(),
               Number(1.0 / hil::sil_scenario::kControlRateHz).c_str());
  for (const PlantFmuVariable& v : vars) {
    double start = 0;
    const char* p = reinterpret_cast<const char*>(&s) + v.offset;
    if (v.kind == VarKind::kReal) {
      std::memcpy(&start, p, sizeof start);
    } else if (v.kind == VarKind::kBoolean) {
      start = *reinterpret_cast<const bool*>(p) ? 1 : 0;
    } else {
      start = *reinterpret_cast<const uint8_t*>(p);
    }
    const bool parameter = std::string(v.causality) == "parameter";
    std::fprintf(out,
                 "    <ScalarVariable name=\"%s\" valueReference=\"%u\" "
                 "causality=\"%s\" variability=\"%s\"%s description=\"%s\">%s</ScalarVariable>\n",
                 Escape(v.name).c_str(), v.value_reference, v.causality,
                 v.variability, parameter ? " initial=\"exact\"" : "", Escape(v.description).c_str(),
                 TypeElement(v, start).c_str());
  }
  std::fprintf(out, "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
  for (const PlantFmuVariable& v : vars) {
    if (std::string(v.causality) == "output") {
      std::fprintf(out, "      <Unknown index=\"%u\"/>\n", v.value_reference + 1);
    }
  }
  std::fprintf(out, "    </Outputs>\n    <InitialUnknowns>\n");
  for (const PlantFmuVariable& v : vars) {
    if (std::string(v.causality) == "output") {
      std::fprintf(out, "      <Unknown index=\"%u\"/>\n", v.value_reference + 1);
    }
  }
  std::fprintf(out, "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
  return std::fclose(out) == 0 ? 0 : 1;
}
