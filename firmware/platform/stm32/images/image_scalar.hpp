// The controller scalar of an image, one selection for the SIL and PIL images:
// HIL_IMAGE_SCALAR_FIXED (the images' CMakeLists sets it on the *-fixed ones)
// picks hil::fixed::ControlFixed (Q16 signals, Q32 integrator), else float
// (hardware single precision on the M4F, soft-float on the M3).
#pragma once

#if defined(HIL_IMAGE_SCALAR_FIXED)
#include "common/fixed/fixed_scalar_math.hpp"
#endif

namespace hil::stm32f4 {

#if defined(HIL_IMAGE_SCALAR_FIXED)
using ImageScalar = fixed::ControlFixed;  // Q16 signals, Q32 integrator
inline constexpr char kImageScalarName[] = "fixed-q16";
#else
using ImageScalar = float;
inline constexpr char kImageScalarName[] = "float";
#endif

}  // namespace hil::stm32f4
