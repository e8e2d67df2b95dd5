// Compile-only check for the Cortex-M4F: the fixed-point type, its math and
// the SP-SD controller instantiated for Q16, Q32 and float. Built by the
// fixed_mcu_compile_check test with arm-none-eabi-g++ (command in
// docs/fixed_point.md) and, as an object library, by the host build.
#include <Eigen/Core>

#include "common/control/spsd_controller.hpp"
#include "common/fixed/fixed_scalar_math.hpp"

namespace hil::fixed {

using V16 = Eigen::Matrix<Q16, 4, 1>;

Q16 McuCheckTanhSin(Q16 a, Q16 b) { return math::Tanh(a * b) + math::Sin(a) / b; }
Q32 McuCheckCosWide(Q32 a, Q32 b) { return math::Tanh(a * b) + math::Cos(a) / b; }
Q16 McuCheckEigen(const V16& a, const V16& b) {
  return a.dot(b) + a.cwiseMax(b).norm() + a.cwiseProduct(b).cwiseMin(b).sum();
}
Q32 McuCheckAccumulate(Q32 acc, Q16 a, Q16 b) { return math::MulAdd<Q16>(acc, a, b); }

}  // namespace hil::fixed

template class hil::control::SpsdController<hil::fixed::Q16>;
template class hil::control::SpsdController<hil::fixed::Q32>;
template class hil::control::SpsdController<float>;
