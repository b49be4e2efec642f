// SPDX-License-Identifier: Apache-2.0
// Test reference only (PipelineParams::fused = false): compute() runs dt_fused.cl instead.
// Stage 4: winner-takes-all over the aggregated volume, with optional parabolic subpixel
// refinement. Only disparities whose match x - d lies inside the right image compete; ties go
// to the smallest disparity. Pixels with no such disparity get INVALID (min_disp - 1).
//
// Options (-D): SUBPIXEL    1 = parabolic refinement, 0 = integer disparities. Default 1.
//               CONFIDENCE  1 = the kernel takes a last argument `peak_ratio` and writes there
//                           each pixel's peak_ratio() (matching_cost.h). Default 0.
#pragma OPENCL FP_CONTRACT OFF

#include "matching_cost.h"

#ifndef SUBPIXEL
#define SUBPIXEL 1
#endif
#ifndef CONFIDENCE
#define CONFIDENCE 0
#endif

__kernel void wta(__global const float* volume, __global float* disp, int rows, int cols,
                  int min_disp, int num_disp
#if CONFIDENCE
                  ,
                  __global float* peak_ratio_out
#endif
)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    // valid d: 0 <= x - d <= cols - 1
    int k0 = max(0, x - (cols - 1) - min_disp);
    int k1 = min(num_disp - 1, x - min_disp);
    if (k0 > k1)
    {
        disp[y * cols + x] = (float)(min_disp - 1);
#if CONFIDENCE
        peak_ratio_out[y * cols + x] = 0.0f;
#endif
        return;
    }
    __global const float* c = volume + ((size_t)y * cols + x) * num_disp;
    int best = k0;
    float best_cost = c[k0];
    for (int k = k0 + 1; k <= k1; ++k)
    {
        float v = c[k];
        if (v < best_cost)
        {
            best_cost = v;
            best = k;
        }
    }
    disp[y * cols + x] = wta_disparity(min_disp, best, k0, k1, c[max(best - 1, k0)], best_cost,
                                       c[min(best + 1, k1)], SUBPIXEL);
#if CONFIDENCE
    float runner_up = INFINITY;  // the smallest cost at least two disparities from the winner
    for (int k = k0; k <= k1; ++k)
        if ((k < best - 1 || k > best + 1) && c[k] < runner_up) runner_up = c[k];
    peak_ratio_out[y * cols + x] = peak_ratio(best_cost, runner_up);
#endif
}
