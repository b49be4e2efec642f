// SPDX-License-Identifier: Apache-2.0
// Stage 3: domain-transform aggregation of every disparity slice of the volume, in place.
// Test reference only (PipelineParams::fused = false): compute() runs dt_fused.cl instead.
// Passes, in this order (W = 0 keeps a cell as it is, constant input stays constant exactly):
//   left-right  I(x) = I(x) + W_hor(x)   * (I(x-1) - I(x))
//   right-left  I(x) = I(x) + W_hor(x+1) * (I(x+1) - I(x))
//   top-bottom  I(y) = I(y) + W_vert(y)  * (I(y-1) - I(y))
//   bottom-top  I(y) = I(y) + W_vert(y+1)* (I(y+1) - I(y))
// (W(x) links x-1 and x, see edge_weights.cl.) Every pass is the recursion of dt_recursion.h.
// One work-item per (row, k) or (column, k), k = get_global_id(0): at each step neighbouring
// work-items touch neighbouring addresses. LR and RL run in one kernel while the row is hot
// (and TB and BT likewise): each (row, k) is independent, so the order of the passes is kept.
#pragma OPENCL FP_CONTRACT OFF

#include "dt_recursion.h"

// Both passes along a line of n cells `stride` apart from v, cell i linked to cell i - 1 by
// the weight at w + i * w_stride: forward (i = 1 .. n-1), then backward (i = n-2 .. 0).
inline void line_passes(__global float* v, size_t stride, __global const float* w, size_t w_stride,
                        int n)
{
    float prev = v[0];
    for (int i = 1; i < n; ++i)
    {
        prev = dt_step(v[i * stride], w[i * w_stride], prev);
        v[i * stride] = prev;
    }
    for (int i = n - 2; i >= 0; --i)
    {
        prev = dt_step(v[i * stride], w[(i + 1) * w_stride], prev);
        v[i * stride] = prev;
    }
}

__kernel void dt_horizontal(__global float* volume, __global const float* w_hor, int rows, int cols,
                            int num_disp)
{
    int k = get_global_id(0), y = get_global_id(1);
    if (k >= num_disp || y >= rows) return;
    line_passes(volume + (size_t)y * cols * num_disp + k, num_disp, w_hor + y * cols, 1, cols);
}

__kernel void dt_vertical(__global float* volume, __global const float* w_vert, int rows, int cols,
                          int num_disp)
{
    int k = get_global_id(0), x = get_global_id(1);
    if (k >= num_disp || x >= cols) return;
    line_passes(volume + (size_t)x * num_disp + k, (size_t)cols * num_disp, w_vert + x, cols, rows);
}
