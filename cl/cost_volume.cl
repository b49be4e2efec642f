// SPDX-License-Identifier: Apache-2.0
// Stage 1: grayscale, census transform and the matching-cost volume.
// The cost_volume kernel is a test reference only: compute() runs dt_fused.cl instead.
//
// Volume layout (shared by every stage): float, continuous, cell (y, x, k) at (y*w + x)*D + k,
// k = d - MIN_DISP. Disparity is innermost so that neighbouring work-items (k, k+1) touch
// neighbouring addresses.
//
// Options (-D), each with a default so the file compiles standalone:
//   CN, CENSUS_R  as in matching_cost.h                                  default 3, 3
//   PIX_VEC       pixels per work-item of the grayscale and the census (1, 2, 4, 8, 16)
//                                                                       default 1
#pragma OPENCL FP_CONTRACT OFF

#include "matching_cost.h"
#include "pixel_vectors.h"

#ifndef PIX_VEC
#define PIX_VEC 1
#endif
#if PIX_VEC > 1
#define PIX_CAT_(a, b) a##b
#define PIX_CAT(a, b)  PIX_CAT_(a, b)
#define PIX_UCHAR      PIX_CAT(uchar, PIX_VEC)
#define PIX_ULONG      PIX_CAT(ulong, PIX_VEC)
#define PIX_UINT       PIX_CAT(uint, PIX_VEC)
#define PIX_LOAD       PIX_CAT(vload, PIX_VEC)
#endif

// BGR -> gray with OpenCV's fixed-point BT.601 weights (cvtColor's integer path: 14 bits).
inline uchar gray_of(__global const uchar* p)
{
#if CN == 3
    return (uchar)((p[0] * 1868u + p[1] * 9617u + p[2] * 4899u + (1u << 13)) >> 14);
#else
    return p[0];
#endif
}

// One work-item per PIX_VEC pixels of a row; 16 (clang-based CPU compilers) are read and
// written as whole vectors, the channels de-interleaved by shuffles.
__kernel void grayscale(__global const uchar* src, int src_step, int src_offset,
                        __global uchar* gray, int rows, int cols)
{
    int x0 = get_global_id(0) * PIX_VEC, y = get_global_id(1);
    if (x0 >= cols || y >= rows) return;
    __global const uchar* p = src + src_offset + y * src_step + x0 * CN;
#if PIX_VEC == 16 && defined(__clang__)
    if (x0 + 16 <= cols)
    {
#if CN == 3
        u8x48_u raw = *(__global const u8x48_u*)p;
        u32x16 v = (CHANNEL_OF_16(raw, 0, u32x16) * 1868u + CHANNEL_OF_16(raw, 1, u32x16) * 9617u +
                    CHANNEL_OF_16(raw, 2, u32x16) * 4899u + (1u << 13)) >>
                   14;
        *(__global u8x16_u*)(gray + y * cols + x0) = __builtin_convertvector(v, u8x16_u);
#else
        *(__global u8x16_u*)(gray + y * cols + x0) = *(__global const u8x16_u*)p;
#endif
        return;
    }
#endif
    for (int x = x0; x < min(x0 + PIX_VEC, cols); ++x, p += CN) gray[y * cols + x] = gray_of(p);
}

// Census: one bit per neighbour of the (2R+1)^2 window in row-major order, the centre skipped,
// set when the neighbour is darker than the centre. Neighbours outside the image are read at the
// nearest border pixel (replicate), so border pixels still get a full descriptor.
inline ulong census_at(__global const uchar* gray, int x, int y, int rows, int cols)
{
    uchar c = gray[y * cols + x];
    ulong b = 0;
    for (int dy = -CENSUS_R; dy <= CENSUS_R; ++dy)
    {
        int yy = clamp(y + dy, 0, rows - 1);
        for (int dx = -CENSUS_R; dx <= CENSUS_R; ++dx)
        {
            if (dx == 0 && dy == 0) continue;
            int xx = clamp(x + dx, 0, cols - 1);
            b = (b << 1) | (ulong)(gray[yy * cols + xx] < c);
        }
    }
    return b;
}

// One work-item per PIX_VEC pixels of a row (PIX_VEC > 1: CPUs, where PoCL vectorizes only
// explicit vectors): the same bits from vector loads; windows that reach the border take the
// one-pixel path.
__kernel void census(__global const uchar* gray, __global ulong* bits, int rows, int cols)
{
    int x0 = get_global_id(0) * PIX_VEC, y = get_global_id(1);
    if (x0 >= cols || y >= rows) return;
#if PIX_VEC > 1
    if (x0 >= CENSUS_R && x0 + PIX_VEC - 1 + CENSUS_R < cols && y >= CENSUS_R &&
        y + CENSUS_R < rows)
    {
        PIX_UCHAR c = PIX_LOAD(0, gray + y * cols + x0);
        // The code in two 32-bit words per lane (one vector register each on AVX-512, instead of
        // two for 64-bit lanes): the first CENSUS_BITS - 32 neighbours into `hi`, the others into
        // `lo`, each shifting in its bit; n < c is -1 per true lane, so w * 2 - (n < c) adds it.
        PIX_UINT lo = 0, hi = 0;
        int i = 0;  // the neighbour's index in row-major order (a constant once unrolled)
#pragma unroll
        for (int dy = -CENSUS_R; dy <= CENSUS_R; ++dy)
#pragma unroll
            for (int dx = -CENSUS_R; dx <= CENSUS_R; ++dx)
            {
                if (dx == 0 && dy == 0) continue;
                PIX_UCHAR n = PIX_LOAD(0, gray + (y + dy) * cols + x0 + dx);
                PIX_UINT m = PIX_CAT(as_uint, PIX_VEC)(PIX_CAT(convert_int, PIX_VEC)(n < c));
                if (i < CENSUS_BITS - 32)
                    hi = (hi << 1) - m;
                else
                    lo = (lo << 1) - m;
                ++i;
            }
        PIX_ULONG b =
            PIX_CAT(convert_ulong, PIX_VEC)(lo) | (PIX_CAT(convert_ulong, PIX_VEC)(hi) << 32);
        PIX_CAT(vstore, PIX_VEC)(b, 0, bits + y * cols + x0);
        return;
    }
#endif
    for (int x = x0; x < min(x0 + PIX_VEC, cols); ++x)
        bits[y * cols + x] = census_at(gray, x, y, rows, cols);
}

// Cost of matching left (x, y) with right (x - d, y): MATCH_COST (matching_cost.h).
// Where x - d falls outside the right image, the cell takes the cost of the nearest column whose
// match is inside (x clamped to [d, w-1+d]): the slice is extended like a replicated border, so
// the invalid columns neither pull the aggregated cost of their neighbours up nor down.
// One work-item per cell; get_global_id(0) is k so that writes are coalesced.
__kernel void cost_volume(__global const uchar* left, int left_step, int left_offset,
                          __global const uchar* right, int right_step, int right_offset,
                          __global const ulong* census_left, __global const ulong* census_right,
                          __global float* volume, int rows, int cols, int min_disp, int num_disp,
                          float alpha)
{
    int k = get_global_id(0), x = get_global_id(1), y = get_global_id(2);
    if (k >= num_disp || x >= cols || y >= rows) return;
    int d = min_disp + k;
    // The nearest column whose match is inside; slices with no match at all (|d| >= cols, never
    // valid in the WTA) read clamped pixels, as dt_fused.cl's lane_cost does (clamp() with
    // its bounds crossed is undefined, and xl - d would leave the row).
    int xl = clamp(min(max(x, max(d, 0)), min(cols - 1, cols - 1 + d)), 0, cols - 1);
    int xr = clamp(xl - d, 0, cols - 1);
    __global const uchar* pl = left + left_offset + y * left_step + xl * CN;
    __global const uchar* pr = right + right_offset + y * right_step + xr * CN;
    int sad = 0;
    for (int c = 0; c < CN; ++c) sad += abs((int)pl[c] - (int)pr[c]);
    int ham = popcount(census_left[y * cols + xl] ^ census_right[y * cols + xr]);
    float cost = MATCH_COST((float)sad, (float)ham, alpha);
    volume[((size_t)y * cols + x) * num_disp + k] = cost;
}
