// SPDX-License-Identifier: Apache-2.0
// Stage 2: classical edge weights of the domain transform, W_hor and W_vert in [0, 1].
//
// W_hor(x, y) is the weight of the link between (x-1, y) and (x, y); W_vert(x, y) the link
// between (x, y-1) and (x, y). A pixel without that neighbour (x = 0, y = 0) gets 0.
//   W = exp(-sqrt(2)/sigma_s * (1 + sigma_s/sigma_c * sum_c |I_c(p) - I_c(q)|))
// with intensities in 0..255 units. The learned CNN replaces this stage with the same outputs.
// W depends only on the integer sum of differences: edge_weights looks it up in a table.
//
// Options (-D): CN       channels of the image (1 or 3), default 3;
//               PIX_VEC  pixels per work-item of edge_weights (1..16), default 1.
#pragma OPENCL FP_CONTRACT OFF

#include "pixel_vectors.h"

#ifndef CN
#define CN 3
#endif

#define TABLE_SIZE (255 * CN + 1)

// The weight of every channel-summed difference s (0..255*CN): the stage needs two exp() per
// pixel but only TABLE_SIZE distinct values, and PoCL's exp is a slow software routine.
__kernel void edge_weight_table(__global float* table, float a, float b)
{
    int s = get_global_id(0);
    if (s < TABLE_SIZE) table[s] = exp(-(a + b * (float)s));
}

#ifndef PIX_VEC
#define PIX_VEC 1
#endif

#if PIX_VEC == 16 && defined(__clang__)
#define EDGE_WHOLE 1

// The channel sums of |I(p) - I(q)| of 16 pixels at p and their neighbours at q.
inline i32x16 channel_sums(__global const uchar* p, __global const uchar* q)
{
#if CN == 3
    u8x48_u a = *(__global const u8x48_u*)p, b = *(__global const u8x48_u*)q;
    i32x16 d0 = CHANNEL_OF_16(a, 0, i32x16) - CHANNEL_OF_16(b, 0, i32x16);
    i32x16 d1 = CHANNEL_OF_16(a, 1, i32x16) - CHANNEL_OF_16(b, 1, i32x16);
    i32x16 d2 = CHANNEL_OF_16(a, 2, i32x16) - CHANNEL_OF_16(b, 2, i32x16);
    // |d| by sign mask (PoCL's abs() on vectors works on pairs of lanes)
    return ((d0 ^ (d0 >> 31)) - (d0 >> 31)) + ((d1 ^ (d1 >> 31)) - (d1 >> 31)) +
           ((d2 ^ (d2 >> 31)) - (d2 >> 31));
#else
    i32x16 d = __builtin_convertvector(*(__global const u8x16_u*)p, i32x16) -
               __builtin_convertvector(*(__global const u8x16_u*)q, i32x16);
    i32x16 sign = d >> 31;
    return (d ^ sign) - sign;
#endif
}
#else
#define EDGE_WHOLE 0
#endif

// One work-item per PIX_VEC pixels of a row; 16 whose neighbours all exist (clang-based CPU
// compilers) are read as whole vectors, the channels de-interleaved by shuffles, and the table
// read lane by lane.
__kernel void edge_weights(__global const uchar* img, int img_step, int img_offset,
                           __global float* w_hor, __global float* w_vert, int rows, int cols,
                           __global const float* table)  // edge_weight_table's
{
    int x0 = get_global_id(0) * PIX_VEC, y = get_global_id(1);
    if (x0 >= cols || y >= rows) return;
#if EDGE_WHOLE
    if (x0 > 0 && y > 0 && x0 + 16 <= cols)
    {
        __global const uchar* p = img + img_offset + y * img_step + x0 * CN;
        i32x16 sh = channel_sums(p, p - CN), sv = channel_sums(p, p - img_step);
        f32x16_u wh, wv;
#pragma unroll
        for (int i = 0; i < 16; ++i)
        {
            wh[i] = table[sh[i]];
            wv[i] = table[sv[i]];
        }
        *(__global f32x16_u*)(w_hor + y * cols + x0) = wh;
        *(__global f32x16_u*)(w_vert + y * cols + x0) = wv;
        return;
    }
#endif
    for (int x = x0; x < min(x0 + PIX_VEC, cols); ++x)
    {
        __global const uchar* p = img + img_offset + y * img_step + x * CN;
        float wh = 0.0f, wv = 0.0f;
        if (x > 0)
        {
            int s = 0;
            for (int c = 0; c < CN; ++c) s += abs((int)p[c] - (int)p[c - CN]);
            wh = table[s];
        }
        if (y > 0)
        {
            int s = 0;
            for (int c = 0; c < CN; ++c) s += abs((int)p[c] - (int)p[c - img_step]);
            wv = table[s];
        }
        w_hor[y * cols + x] = wh;
        w_vert[y * cols + x] = wv;
    }
}
