// SPDX-License-Identifier: Apache-2.0
// Definitions shared by the kernel files that compute matching costs or pick disparities
// (cost_volume.cl, wta.cl, dt_fused.cl), so that the formulas live in one place. A .cl file
// includes it as #include "matching_cost.h": the embedder (cmake/embed_kernels_script.cmake)
// pastes it in place of that line, and the build's clang check passes -I cl.
//
// Options (-D), each with a default:
//   CN         channels of the input images (1 or 3, BGR)                 default 3
//   CENSUS_R   census window radius (window 2R+1, 1..3)                   default 3
#ifndef OPENCV_DT_MATCHING_COST_H
#define OPENCV_DT_MATCHING_COST_H

#ifndef CN
#define CN 3
#endif
#ifndef CENSUS_R
#define CENSUS_R 3
#endif
#define CENSUS_BITS ((2 * CENSUS_R + 1) * (2 * CENSUS_R + 1) - 1)

// The cost of a match from its SAD (0..255*CN) and its census Hamming distance
// (0..CENSUS_BITS), given as floats (scalars or vectors):
//   alpha * SAD/(255*CN) + (1 - alpha) * hamming/CENSUS_BITS, both terms in [0, 1],
// computed as SAD * wsad + hamming * wham with the two weights rounded to float first
// (wsad = alpha * (1/(255*CN)), wham = (1 - alpha) * (1/CENSUS_BITS): uniform, so two multiplies
// and an add per cell), in this order of operations everywhere (the C++ reference and the
// trainer too), so that with contraction off every path rounds alike.
#define MATCH_COST(fsad, fham, alpha)                                                              \
    ((fsad) * ((alpha) * (1.0f / (255.0f * CN))) +                                                 \
     (fham) * ((1.0f - (alpha)) * (1.0f / CENSUS_BITS)))

// Sub-pixel refinement of a winner-takes-all: the offset of the vertex of the parabola through
// the costs at k - 1, k and k + 1 (cm, c0, cp) from k, or 0 when it is not convex.
inline float parabola_offset(float cm, float c0, float cp)
{
    float denom = cm + cp - 2.0f * c0;
    return denom > 0.0f ? (cm - cp) / (2.0f * denom) : 0.0f;
}

// The disparity of a winner-takes-all over the disparity indices [k0, k1] won by `best` with
// cost c0: min_disp + best, plus with `subpixel` the parabola's offset through the neighbours'
// costs cm (best - 1) and cp (best + 1) where both are in [k0, k1] (a caller may pass any cost
// for a neighbour outside).
inline float wta_disparity(int min_disp, int best, int k0, int k1, float cm, float c0, float cp,
                           bool subpixel)
{
    float d = (float)(min_disp + best);
    if (subpixel && best > k0 && best < k1) d += parabola_offset(cm, c0, cp);
    return d;
}

// The confidence of a winner-takes-all from the winner's aggregated cost c1 and the runner-up's
// c2 (the smallest cost at least two disparities away from the winner: its neighbours belong to
// the winner's own minimum): 1 - c1/c2, in [0, 1] since c1 <= c2; 0 when there is no runner-up
// (c2 = +inf) or both are 0 (a flat cost: any disparity fits).
inline float peak_ratio(float c1, float c2)
{
    return c2 > 0.0f && c2 < INFINITY ? 1.0f - c1 / c2 : 0.0f;
}

#endif
