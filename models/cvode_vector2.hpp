// Internal to models/ (includes SUNDIALS): a serial N_Vector of length 2 whose operations are
// written out for two elements.
//
// The Poncelet state (z, v) is two numbers, so CVODE's time goes to the overhead of its generic
// vector kernels (length checks, loops, the special cases of N_VLinearSum), not to arithmetic:
// the predictor alone calls N_VLinearSum q(q+1)/2 times a step. This vector is a serial one
// (NV_DATA_S works, clones inherit the ops) with every operation CVODE, the fixed-point solver
// and the dense linear solver call replaced by straight-line code, fused and array operations
// included. Each element is computed with the same expression as in the serial kernels' general
// case, in the same order.
#pragma once

#include <nvector/nvector_serial.h>

namespace gi::models::detail {

// N_VNew_Serial(2, ctx) with the two-element operations installed; nullptr on failure.
N_Vector new_vector2(SUNContext ctx);

}  // namespace gi::models::detail
