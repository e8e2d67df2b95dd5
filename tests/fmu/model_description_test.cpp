// modelDescription.xml as the importer reads it: a good one, and each way a
// bad one is refused with the file, the line and the cause.
#include "hil_plant/fmu/model_description.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

using hil::fmu::Causality;
using hil::fmu::ParseModelDescription;
using hil::fmu::VarType;

std::string Doc(const std::string& root_attrs, const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<fmiModelDescription " + root_attrs + ">\n" + body +
         "</fmiModelDescription>\n";
}
const std::string kRoot = "fmiVersion=\"2.0\" modelName=\"m\" guid=\"{g}\"";
const std::string kCs = "<CoSimulation modelIdentifier=\"m\"/>\n";

std::string Var(const std::string& attrs, const std::string& type = "<Real/>") {
  return "<ModelVariables><ScalarVariable " + attrs + ">" + type +
         "</ScalarVariable></ModelVariables>\n";
}

// The error message of a document that must be refused.
std::string Refused(const std::string& xml) {
  const auto md = ParseModelDescription(xml, "x.fmu!modelDescription.xml");
  EXPECT_FALSE(md) << "accepted: " << xml;
  return md ? "" : md.error.Message();
}

TEST(ModelDescription, ReadsInterfaceExperimentAndVariables) {
  const std::string xml = Doc(
      kRoot,
      "<CoSimulation modelIdentifier=\"plant\" canHandleVariableCommunicationStepSize=\"true\"/>\n"
      "<DefaultExperiment startTime=\"0.5\" stopTime=\"3\" stepSize=\"1e-3\"/>\n"
      "<ModelVariables>\n"
      "<ScalarVariable name=\"u\" valueReference=\"7\" causality=\"input\"><Real start=\"1.5\"/>"
      "</ScalarVariable>\n"
      "<ScalarVariable name=\"on\" valueReference=\"2\" causality=\"parameter\" "
      "variability=\"fixed\"><Boolean start=\"true\"/></ScalarVariable>\n"
      "<ScalarVariable name=\"y\" valueReference=\"3\" causality=\"output\"><Real/>"
      "</ScalarVariable>\n"
      "</ModelVariables>\n");
  const auto md = ParseModelDescription(xml, "f");
  ASSERT_TRUE(md) << md.error.Message();
  EXPECT_EQ(md->model_identifier, "plant");
  EXPECT_TRUE(md->can_handle_variable_step);
  EXPECT_EQ(md->default_start_s.value(), 0.5);
  EXPECT_EQ(md->default_stop_s.value(), 3.0);
  EXPECT_EQ(md->default_step_s.value(), 1e-3);
  ASSERT_EQ(md->variables.size(), 3u);
  const auto* u = md->Find("u");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->value_reference, 7u);
  EXPECT_EQ(u->causality, Causality::kInput);
  EXPECT_EQ(u->start.value(), 1.5);
  EXPECT_EQ(md->Find("on")->type, VarType::kBoolean);
  EXPECT_EQ(md->Find("on")->start.value(), 1.0);
  EXPECT_FALSE(md->Find("y")->start.has_value());
  EXPECT_EQ(md->Find("nope"), nullptr);
}

TEST(ModelDescription, RefusesEachBadDocumentNamingFileLineAndCause) {
  EXPECT_NE(Refused("<fmiModelDescription").find("not well-formed XML"), std::string::npos);
  EXPECT_NE(Refused("<other/>").find("root element is not fmiModelDescription"), std::string::npos);
  EXPECT_NE(Refused(Doc("fmiVersion=\"1.0\" modelName=\"m\" guid=\"g\"", kCs)).find("FMI 2.0 FMUs only"),
            std::string::npos);
  EXPECT_NE(Refused(Doc("fmiVersion=\"3.0\" modelName=\"m\" guid=\"g\"", kCs)).find("fmiVersion"),
            std::string::npos);
  EXPECT_NE(Refused(Doc("modelName=\"m\" guid=\"g\"", kCs)).find("no fmiVersion"), std::string::npos);
  EXPECT_NE(Refused(Doc(kRoot, "<ModelExchange modelIdentifier=\"m\"/>\n")).find("no co-simulation"),
            std::string::npos);
  EXPECT_NE(Refused(Doc(kRoot, "<CoSimulation modelIdentifier=\"../evil\"/>\n")).find("not a file name"),
            std::string::npos);
  EXPECT_NE(Refused(Doc(kRoot, kCs + Var("name=\"a\""))).find("valueReference"), std::string::npos);
  EXPECT_NE(Refused(Doc(kRoot, kCs + Var("name=\"a\" valueReference=\"-1\""))).find("valueReference"),
            std::string::npos);
  EXPECT_NE(Refused(Doc(kRoot, kCs + Var("name=\"a\" valueReference=\"1\" causality=\"sideways\"")))
                .find("causality"),
            std::string::npos);
  EXPECT_NE(Refused(Doc(kRoot, kCs + Var("name=\"a\" valueReference=\"1\"", "<Real start=\"x\"/>")))
                .find("not a finite number"),
            std::string::npos);
  EXPECT_NE(Refused(Doc(kRoot, kCs + Var("name=\"a\" valueReference=\"1\"", "")))
                .find("no type element"),
            std::string::npos);
  EXPECT_NE(Refused(Doc(kRoot, kCs + "<DefaultExperiment stepSize=\"inf\"/>\n")).find("stepSize"),
            std::string::npos);
  const std::string twice =
      "<ModelVariables><ScalarVariable name=\"a\" valueReference=\"1\"><Real/></ScalarVariable>"
      "<ScalarVariable name=\"a\" valueReference=\"2\"><Real/></ScalarVariable></ModelVariables>";
  EXPECT_NE(Refused(Doc(kRoot, kCs + twice)).find("a second variable"), std::string::npos);
  // The line of the offending element is named.
  EXPECT_NE(Refused(Doc(kRoot, kCs + Var("name=\"a\""))).find("modelDescription.xml:4"),
            std::string::npos);
}

}  // namespace
