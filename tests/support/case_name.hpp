// Parameterised gtest suites whose parameter is a case struct with a `name`:
// INSTANTIATE_TEST_SUITE_P(..., hil::testing::CaseName()) names each test
// after its case.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace hil::testing {

struct CaseName {
  template <typename Case>
  std::string operator()(const ::testing::TestParamInfo<Case>& info) const {
    return info.param.name;
  }
};

}  // namespace hil::testing
