// libFuzzer harness: the FMU importer's modelDescription.xml reader
// (hil::fmu::ParseModelDescription, libexpat) on arbitrary bytes. It must
// return a description or an error, never crash, abort or hang, and:
//  - an error names the file (with a line where the XML had one) and a reason;
//  - a description has an FMI 2.x version, a co-simulation model identifier
//    that is a plain file name, variables with distinct non-empty names, and
//    finite start values.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "hil_plant/fmu/model_description.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  const auto md = hil::fmu::ParseModelDescription(xml, "fuzz.xml");
  if (!md) {
    HIL_FUZZ_CHECK(md.error.file.rfind("fuzz.xml", 0) == 0);
    HIL_FUZZ_CHECK(!md.error.reason.empty());
    return 0;
  }
  HIL_FUZZ_CHECK(md->fmi_version.rfind("2.", 0) == 0);
  HIL_FUZZ_CHECK(!md->model_identifier.empty());
  HIL_FUZZ_CHECK(md->model_identifier.find('/') == std::string::npos);
  HIL_FUZZ_CHECK(md->model_identifier != "..");
  std::set<std::string> names;
  for (const auto& v : md->variables) {
    HIL_FUZZ_CHECK(!v.name.empty());
    HIL_FUZZ_CHECK(names.insert(v.name).second);
    HIL_FUZZ_CHECK(!v.start || std::isfinite(*v.start));
    HIL_FUZZ_CHECK(md->Find(v.name) == &v);
  }
  return 0;
}
