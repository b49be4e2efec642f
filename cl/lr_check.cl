// SPDX-License-Identifier: Apache-2.0
// Stage 5: left-right consistency check, MC-CNN style interpolation of the pixels that fail it,
// the median post-filter and the conversion to the output type.
//
// Disparities are float pixels; a value below min_disp - 0.5 means "no disparity" (the stages
// write exactly min_disp - 1). Labels: 0 = correct, 1 = mismatch, 2 = occlusion (or no value).
// Options (-D): MEDIAN_R  radius of the median window (1 or 2), default 1.
//               PIX_VEC   pixels per work-item of the median and of weighted_median_fill (1, 4,
//                         8 or 16), default 1; weighted_median_fill has a vector path for 8 and
//                         16 with clang-based compilers (PoCL), else it loops over the pixels.
//               WMF_CN    channels of weighted_median_fill's image (1 or 3), default 3: the
//                         host sets it.
//               WMF_TAPS, WMF_RADIUS2, WMF_BINS  weighted_median_fill's window: rows and
//                         columns of samples, default 9, the samples it keeps (kx^2 + ky^2 <=
//                         WMF_RADIUS2, in samples from the centre), default 16 (a disc of 49),
//                         and its bins, a power of two, default 64; the host passes the C++
//                         reference's kWmfTaps, kWmfRadius2 and kWmfBins.
//               OCC_MARGIN  pixels refine_occlusions looks past the disparity step for the object's
//                         edge, default 8 (the C++ reference's kOcclusionMargin: change both).
//               OCC_ISLAND_RUN, OCC_ISLAND_COLOUR  the islands of correct pixels refine_occlusions
//                         makes occlusions (occlusion_island): shorter than OCC_ISLAND_RUN
//                         pixels, default 6, colour difference below OCC_ISLAND_COLOUR, default
//                         24 (the C++ reference's kOcclusionIslandRun, kOcclusionIslandColour).
//               OCC_PASSES  passes of widening and islands, default 2 (kOcclusionPasses): an
//                         island made occlusion joins two runs, which the next pass widens.
//               FILL_LINE_RUN, FILL_LINE_SLOPE  the left edge's line (edge_line): correct pixels
//                         it is fitted to, default 24, and its steepest slope, default 0.25;
//                         the C++ reference's kFillLineRun and kFillLineSlope, change both.
#pragma OPENCL FP_CONTRACT OFF

#include "pixel_vectors.h"

#ifndef MEDIAN_R
#define MEDIAN_R 1
#endif
#ifndef PIX_VEC
#define PIX_VEC 1
#endif
#ifndef WMF_CN
#define WMF_CN 3
#endif
#ifndef WMF_TAPS
#define WMF_TAPS 9
#endif
#ifndef WMF_RADIUS2
#define WMF_RADIUS2 16
#endif
#ifndef WMF_BINS
#define WMF_BINS 64
#endif
#ifndef FILL_LINE_RUN
#define FILL_LINE_RUN 24
#endif
#ifndef FILL_LINE_SLOPE
#define FILL_LINE_SLOPE 0.25f
#endif
#define PIX_CAT_(a, b) a##b
#define PIX_CAT(a, b)  PIX_CAT_(a, b)
#if PIX_VEC > 1
#define PIX_FLOAT PIX_CAT(float, PIX_VEC)
#define PIX_INT   PIX_CAT(int, PIX_VEC)
#define PIX_LOAD  PIX_CAT(vload, PIX_VEC)
#define PIX_STORE PIX_CAT(vstore, PIX_VEC)
#endif
#define LABEL_CORRECT   0
#define LABEL_MISMATCH  1
#define LABEL_OCCLUSION 2
#define LABEL_OUTSIDE   3  // fill's one-pixel border around the labels: a walk stops there

// rint(v) for |v| < 2^22: adding 1.5 * 2^23 leaves no fraction bits, so the sum is rounded to an
// integer in the default mode (to nearest, ties to even) exactly as rint rounds; PoCL's rint is
// a branchy software routine per call.
inline float rint_small(float v)
{
    const float magic = 12582912.0f;  // 1.5 * 2^23
    return (v + magic) - magic;
}

// The mismatch test below asks, for a pixel x that failed its own check, whether some integer
// disparity d of the range is consistent with the right view: |d - dR(x - d)| <= max_diff. Seen
// from the right pixel xr = x - d, that is x = xr + d for the integers d near dR(xr): lr_hits
// marks, one work-item per row, every x some right pixel makes consistent, so that lr_check
// reads one byte instead of scanning the range (which took 85 % of its time). The same
// comparisons as the scan of the C++ reference, so the same labels.
__kernel void lr_hits(__global const float* disp_right, __global uchar* hit, int rows, int cols,
                      int min_disp, int num_disp, float max_diff)
{
    int y = get_global_id(0);
    if (y >= rows) return;
    __global const float* dr = disp_right + y * cols;
    __global uchar* h = hit + y * cols;
    for (int x = 0; x < cols; ++x) h[x] = 0;
    float invalid_below = (float)min_disp - 0.5f;
    int d_max = min_disp + num_disp - 1;
    for (int xr = 0; xr < cols; ++xr)
    {
        float v = dr[xr];
        if (!(v >= invalid_below)) continue;
        // candidates around [v - max_diff, v + max_diff] (a superset: truncation, one more each
        // way), clamped to the range before the conversion; the exact test picks the hits
        float lo_f = v - max_diff, hi_f = v + max_diff;
        lo_f = lo_f < (float)min_disp ? (float)min_disp : lo_f;  // (PoCL's fmin/fmax are calls)
        hi_f = hi_f > (float)d_max ? (float)d_max : hi_f;
        int lo = max(min_disp, (int)lo_f - 1), hi = min(d_max, (int)hi_f + 1);
        for (int d = lo; d <= hi; ++d)
        {
            int x = xr + d;
            if (x >= 0 && x < cols && fabs((float)d - v) <= max_diff) h[x] = 1;
        }
    }
}

// Correct when |dL(x) - dR(x - dL(x))| <= max_diff (subpixel values as they are). Otherwise a
// mismatch when some other integer disparity d of the range is consistent (lr_hits), else an
// occlusion. Straight-line code: PoCL vectorizes it across work-items.
__kernel void lr_check(__global const float* disp_left, __global const float* disp_right,
                       __global const uchar* hit, __global uchar* label, int rows, int cols,
                       int min_disp, float max_diff)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    __global const float* dr = disp_right + y * cols;
    float invalid_below = (float)min_disp - 0.5f;
    float dl = disp_left[y * cols + x];
    uchar l = LABEL_OCCLUSION;
    if (dl >= invalid_below)
    {
        int xr = (int)rint_small((float)x - dl);  // |x - dl| < 2^22 for any image and range
        bool inside = xr >= 0 && xr < cols;
        float v = dr[clamp(xr, 0, cols - 1)];
        if (inside && v >= invalid_below && fabs(dl - v) <= max_diff)
            l = LABEL_CORRECT;
        else if (hit[y * cols + x])
            l = LABEL_MISMATCH;
    }
    label[y * cols + x] = l;
}

// Occlusions widened to the object's edge. Window aggregation fattens a foreground object into
// the background it occludes in both views alike, so part of the occlusion passes the check with
// the foreground's disparity and the labelled occlusion lies beside it. One work-item per row:
// a run of pixels not labelled correct whose right neighbour is nearer than its left one by
// gap > 1 (the foreground on the right: an occlusion of the left view) takes the correct pixels
// after it up to a colour edge within ceil(gap) + OCC_MARGIN pixels (the largest channel
// difference of two neighbours >= OCC_EDGE_MIN; the margin because the aggregation fattens the
// foreground by about its support, whatever the step): the last such edge before which each
// pixel from the run on is nearer in colour to the background (the run's left neighbour) than to
// the edge's first pixel, so that a texture edge of the background does not stop it; a run that
// holds an occlusion or was widened becomes all occlusion, so that the fill gives it the
// background. Then the islands (occlusion_island) become occlusion, and both steps run again
// (OCC_PASSES): an island joins two runs, which the next pass widens.
// `image`: the left view (cn = 1 or 3 channels, row step img_step, offset img_offset).
#define OCC_EDGE_MIN 16
#ifndef OCC_MARGIN
#define OCC_MARGIN 8
#endif
#ifndef OCC_ISLAND_RUN
#define OCC_ISLAND_RUN 6
#endif
#ifndef OCC_ISLAND_COLOUR
#define OCC_ISLAND_COLOUR 24
#endif
#ifndef OCC_PASSES
#define OCC_PASSES 2
#endif

inline int colour_diff(__global const uchar* p, __global const uchar* q, int cn)
{
    int m = 0;
    for (int c = 0; c < cn; ++c) m = max(m, (int)abs_diff(p[c], q[c]));
    return m;
}

// Whether each pixel of [b, e) is nearer in colour to the background (pixel bg) than to e.
inline bool nearer_background(__global const uchar* im, int cn, int bg, int b, int e)
{
    for (int k = b; k < e; ++k)
        if (colour_diff(im + k * cn, im + bg * cn, cn) >= colour_diff(im + k * cn, im + e * cn, cn))
            return false;
    return true;
}

// The end of the widening of run [a, b) (b: its first correct pixel), or b when none: the last of
// the range's colour edges up to which every pixel from b is nearer the background's colour.
inline int occlusion_end(__global const float* d, __global const uchar* lab,
                         __global const uchar* im, int cn, int a, int b, int cols)
{
    if (a == 0 || b >= cols) return b;
    float gap = d[b] - d[a - 1];
    if (!(gap > 1.0f)) return b;
    int steps = (int)gap;  // ceil(gap): gap < 2^22
    if ((float)steps < gap) ++steps;
    int hi = min(cols - 1, b + steps + OCC_MARGIN), e = b;
    for (int k = b + 1; k <= hi && lab[k] == LABEL_CORRECT; ++k)
    {
        if (colour_diff(im + k * cn, im + (k - 1) * cn, cn) < OCC_EDGE_MIN) continue;
        if (!nearer_background(im, cn, a - 1, b, k)) break;
        e = k;
    }
    return e;
}

// Whether the correct run [a, b) (0 < a, b < cols) is an island of an occlusion: shorter than
// OCC_ISLAND_RUN, beside an occlusion and of the colour of the pixels on both sides of it (largest
// channel difference < OCC_ISLAND_COLOUR). The aggregation leaves such islands with the
// foreground's disparity inside the background it occludes, where the fill would take them for the
// background; a thin object (a pole) has a colour of its own and stays.
inline bool occlusion_island(__global const uchar* o, __global const uchar* im, int cn, int a,
                             int b)
{
    if (b - a >= OCC_ISLAND_RUN || (o[a - 1] != LABEL_OCCLUSION && o[b] != LABEL_OCCLUSION))
        return false;
    for (int k = a; k < b; ++k)
        if (colour_diff(im + k * cn, im + (a - 1) * cn, cn) >= OCC_ISLAND_COLOUR ||
            colour_diff(im + k * cn, im + b * cn, cn) >= OCC_ISLAND_COLOUR)
            return false;
    return true;
}

// One pass of the widening over a row's labels `o`, in place: it reads only the pixels after the
// run it widens, which it has not written yet, so in place is the same as from a copy.
inline void widen_occlusions(__global const float* d, __global const uchar* im, int cn,
                             __global uchar* o, int cols)
{
    int x = 0;
    while (x < cols)
    {
        if (o[x] == LABEL_CORRECT)
        {
            ++x;
            continue;
        }
        int a = x;
        bool occluded = false;
        for (; x < cols && o[x] != LABEL_CORRECT; ++x) occluded |= o[x] == LABEL_OCCLUSION;
        int e = occlusion_end(d, o, im, cn, a, x, cols);
        if (occluded || e > x)
            for (int k = a; k < e || k < x; ++k) o[k] = LABEL_OCCLUSION;
        x = e > x ? e : x;
    }
}

// Makes the islands of a row's widened labels occlusions, left to right.
inline void fill_occlusion_islands(__global uchar* o, __global const uchar* im, int cn, int cols)
{
    int x = 0;
    while (x < cols)
    {
        if (o[x] != LABEL_CORRECT)
        {
            ++x;
            continue;
        }
        int a = x;
        while (x < cols && o[x] == LABEL_CORRECT) ++x;
        if (a > 0 && x < cols && occlusion_island(o, im, cn, a, x))
            for (int k = a; k < x; ++k) o[k] = LABEL_OCCLUSION;
    }
}

__kernel void refine_occlusions(__global const float* disp, __global const uchar* image,
                                int img_step, int img_offset, int cn, __global const uchar* label,
                                __global uchar* out, int rows, int cols)
{
    int y = get_global_id(0);
    if (y >= rows) return;
    __global const float* d = disp + y * cols;
    __global const uchar* lab = label + y * cols;
    __global const uchar* im = image + img_offset + y * img_step;
    __global uchar* o = out + y * cols;
    for (int x = 0; x < cols; ++x) o[x] = lab[x];
    // (this work-item reads back only its own writes)
    for (int pass = 0; pass < OCC_PASSES; ++pass)
    {
        widen_occlusions(d, im, cn, o, cols);
        fill_occlusion_islands(o, im, cn, cols);
    }
}

// Interpolation (MC-CNN): an occluded pixel takes the nearest correct pixel to its left (the
// background), or to its right when there is none on the left; a mismatched pixel takes the
// median (lower median) of the nearest correct pixels along 16 directions, or the occlusion rule
// when no direction finds one; a pixel whose row has no correct pixel at all keeps its own value.
// A pixel with no correct pixel to its left on the row (the left edge, where the columns x < d
// are unmatchable and nothing is confirmed) is extrapolated first (left_edge_value): those
// columns hold the near surfaces, so it takes the nearest correct pixel to its right, continued
// along the row's line when the row's next correct pixels lie on a gentle slope (edge_line: a
// wall or floor slanted in x keeps its slope into the columns no camera pair sees), or the
// nearer of that and the farther of the nearest correct pixels down-right and up-right (the
// foreground reaching the edge when both diagonals see it; one diagonal alone is often a slanted
// ground plane).
// Reads only pixels labelled correct (and the pixel itself), so every pixel is independent.
__constant float dir_x[16] = { 1.0f,  0.9238795f,  0.7071068f,  0.3826834f,
                               0.0f,  -0.3826834f, -0.7071068f, -0.9238795f,
                               -1.0f, -0.9238795f, -0.7071068f, -0.3826834f,
                               0.0f,  0.3826834f,  0.7071068f,  0.9238795f };
__constant float dir_y[16] = { 0.0f,  0.3826834f,  0.7071068f,  0.9238795f,
                               1.0f,  0.9238795f,  0.7071068f,  0.3826834f,
                               0.0f,  -0.3826834f, -0.7071068f, -0.9238795f,
                               -1.0f, -0.9238795f, -0.7071068f, -0.3826834f };

// The walks' offsets: steps[i * max_r + r - 1] = (rint(dir_x[i] r), rint(dir_y[i] r)) for
// 1 <= r <= max_r, and the same offset in the bordered labels (row stride lstride) in
// lsteps, computed once per frame so that a walk step is a table read instead of two roundings
// (PoCL's rint is a branchy software routine: it made the walks 4x slower). Every walk leaves
// the image within rows + cols + 1 steps (|dx| + |dy| >= r - 1), the host's max_r, and moves
// at most one pixel per coordinate per step (|dir| <= 1), so it always lands on the border.
__kernel void fill_steps(__global int2* steps, __global int* lsteps, int max_r, int lstride)
{
    int r = get_global_id(0) + 1, i = get_global_id(1);
    if (r > max_r || i >= 16) return;
    int2 o = (int2)((int)rint(dir_x[i] * (float)r), (int)rint(dir_y[i] * (float)r));
    steps[i * max_r + r - 1] = o;
    lsteps[i * max_r + r - 1] = o.y * lstride + o.x;
}

// A pixel that is not correct and not outside: the walks go on through it.
#define WALK_ON(l) ((l) == LABEL_MISMATCH || (l) == LABEL_OCCLUSION)

// The 8 lattice directions (even i: axes and diagonals) visit the lattice points p + k (dx, dy),
// k = 1, 2, ... in order (rint(0.7071 r) takes every k, some twice), so their walk's first
// correct pixel is the nearest correct pixel on the line through p: one scan per line finds it
// for every pixel of the line. The scans write, for lattice direction i, the number of steps k
// to that pixel into plane i / 2 of `dist` (rows x cols each; 0: none inside the image).
// `lab`: the bordered labels' (0, 0).

// The rows (directions 0 and 8), one work-item per row, both ways.
__kernel void fill_scan_rows(__global const uchar* label, int lstride, __global ushort* dist,
                             int rows, int cols)
{
    int y = get_global_id(0);
    if (y >= rows) return;
    __global const uchar* lab = label + (y + 1) * lstride + 1;
    __global ushort* dw = dist + 4 * (size_t)rows * cols + y * cols;  // direction 8: -x
    __global ushort* de = dist + y * cols;                            // direction 0: +x
    int last = -1;
    for (int x = 0; x < cols; ++x)
    {
        dw[x] = last < 0 ? 0 : (ushort)(x - last);
        if (lab[x] == LABEL_CORRECT) last = x;
    }
    last = -1;
    for (int x = cols - 1; x >= 0; --x)
    {
        de[x] = last < 0 ? 0 : (ushort)(last - x);
        if (lab[x] == LABEL_CORRECT) last = x;
    }
}

// 16 ushorts to any 2-byte aligned address in one vector store: PoCL's vstore16 on ushort stores
// lane by lane.
#if defined(__clang__)
#define STORE_USHORT16(v, p) (*(__global u16x16_u*)(p) = (v))
#else
#define STORE_USHORT16(v, p) vstore16(v, 0, p)
#endif

// Columns (j = 0: directions 4 and 12), diagonals x - y = const (j = 1: 2 and 10) and
// anti-diagonals x + y = const (j = 2: 6 and 14), scanned down and up the rows: work-item t
// takes 16 adjacent lines, whose pixels on a row are 16 adjacent pixels (one vector; lanes
// outside the image are skipped), so that every step reads and writes contiguous memory.
// Line c of a family is at x = c (columns), c - (rows - 1) + y (diagonals), c - y (anti).
__kernel void fill_scan_lines(__global const uchar* label, int lstride, __global ushort* dist,
                              int rows, int cols)
{
    int t = get_global_id(0), j = get_global_id(1);
    int lines = j == 0 ? cols : rows + cols - 1;
    if (j >= 3 || 16 * t >= lines) return;
    size_t plane = (size_t)rows * cols;
    // the directions the downward and the upward scans fill
    int down = j == 0 ? 12 : j == 1 ? 10 : 14, up = j == 0 ? 4 : j == 1 ? 2 : 6;
    __global ushort* dd = dist + (down / 2) * plane;
    __global ushort* du = dist + (up / 2) * plane;
    __global const uchar* lab = label + lstride + 1;
    const int c0 = 16 * t;
    for (int pass = 0; pass < 2; ++pass)
    {
        __global ushort* d = pass == 0 ? dd : du;
        int16 last = -1;  // the row of each line's last correct pixel
        for (int i = 0; i < rows; ++i)
        {
            int y = pass == 0 ? i : rows - 1 - i;
            // x of lane 0 on row y; lane l is at x0 + l
            int x0 = j == 0 ? c0 : j == 1 ? c0 - (rows - 1) + y : c0 - y;
            int16 steps = pass == 0 ? y - last : last - y;
            ushort16 out = convert_ushort16(select((int16)0, steps, last >= 0));
            int16 correct;
            if (x0 >= 0 && x0 + 16 <= cols && c0 + 16 <= lines)  // the whole vector inside
            {
                STORE_USHORT16(out, d + y * cols + x0);
                correct = convert_int16(vload16(0, lab + y * lstride + x0)) == LABEL_CORRECT;
            }
            else  // lane by lane; lanes outside never see a correct pixel
            {
                int cl[16];
                for (int l = 0; l < 16; ++l)
                {
                    int xl = x0 + l;
                    bool in = xl >= 0 && xl < cols && c0 + l < lines;
                    if (in) d[y * cols + xl] = out[l];
                    cl[l] = in && lab[y * lstride + xl] == LABEL_CORRECT ? -1 : 0;
                }
                correct = vload16(0, cl);
            }
            last = select(last, (int16)y, correct);
        }
    }
}

// The lower median of a mismatched pixel's values without branches: the 16 directions' values
// (+inf where a direction found none) through Batcher's odd-even merge sort of 16 inputs; the n
// found values are then its first n and element (n - 1) / 2 is the value the insertion sort of
// the C++ reference picks (tests/test_median_network.cpp proves that it sorts every input).
// clang-format off
#define FILL_NET_16 \
    CS(0,1) CS(2,3) CS(0,2) CS(1,3) CS(1,2) CS(4,5) CS(6,7) CS(4,6) CS(5,7) CS(5,6) CS(0,4) \
    CS(2,6) CS(2,4) CS(1,5) CS(3,7) CS(3,5) CS(1,2) CS(3,4) CS(5,6) CS(8,9) CS(10,11) CS(8,10) \
    CS(9,11) CS(9,10) CS(12,13) CS(14,15) CS(12,14) CS(13,15) CS(13,14) CS(8,12) CS(10,14) \
    CS(10,12) CS(9,13) CS(11,15) CS(11,13) CS(9,10) CS(11,12) CS(13,14) CS(0,8) CS(4,12) \
    CS(4,8) CS(2,10) CS(6,14) CS(6,10) CS(2,4) CS(6,8) CS(10,12) CS(1,9) CS(5,13) CS(5,9) \
    CS(3,11) CS(7,15) CS(7,11) CS(3,5) CS(7,9) CS(11,13) CS(1,2) CS(3,4) CS(5,6) CS(7,8) \
    CS(9,10) CS(11,12) CS(13,14)
// clang-format on

// The row's surface continued to the left edge: the least-squares line through the
// FILL_LINE_RUN disparities from the nearest correct pixel (k0 steps right of pixel x) on, at x,
// clamped to [lo, hi]; `fallback` (that pixel's value) when one of them is not correct, the row
// ends first, or the line is steeper than FILL_LINE_SLOPE (a depth edge, not a slanted surface).
// `d`, `lab`: the row's disparities and bordered labels at x.
inline float edge_line(__global const float* d, __global const uchar* lab, int x, int k0, int cols,
                       float lo, float hi, float fallback)
{
    if (x + k0 + FILL_LINE_RUN > cols) return fallback;
    const float c = 0.5f * (float)(FILL_LINE_RUN - 1);
    float sum = 0.0f, moment = 0.0f;
    for (int k = 0; k < FILL_LINE_RUN; ++k)
    {
        if (lab[k0 + k] != LABEL_CORRECT) return fallback;
        float v = d[k0 + k];
        sum += v;
        moment += ((float)k - c) * v;
    }
    const float n = (float)FILL_LINE_RUN;
    float slope = moment / (n * (n * n - 1.0f) / 12.0f);
    if (!(fabs(slope) <= FILL_LINE_SLOPE)) return fallback;
    float v = sum / n + slope * ((float)(-k0) - c);
    return v < lo ? lo : v > hi ? hi : v;
}

// The left-edge extrapolation above from fill_scan's steps along the lattice directions 0 (+x),
// 2 (+x, +y) and 14 (+x, -y); false when none of them finds a correct pixel.
inline bool left_edge_value(__global const float* disp, __global const uchar* lab,
                            __global const ushort* dist, int idx, size_t plane, int x, int cols,
                            float lo, float hi, float* value)
{
    int k0 = dist[idx], k2 = dist[plane + idx], k14 = dist[7 * plane + idx];
    float v2 = k2 > 0 ? disp[idx + k2 * (cols + 1)] : INFINITY;
    float v14 = k14 > 0 ? disp[idx + k14 * (1 - cols)] : INFINITY;
    float diag = v2 < v14 ? v2 : v14;
    if (k0 > 0)
    {
        float v0 = disp[idx + k0];
        *value = diag < INFINITY && diag > v0 ? diag
                                              : edge_line(disp + idx, lab, x, k0, cols, lo, hi, v0);
        return true;
    }
    if (!(diag < INFINITY)) return false;
    *value = diag;
    return true;
}

// `label`: the labels with a one-pixel border of LABEL_OUTSIDE (row stride lstride), so that a
// walk step is one offset read and one label read, without bounds checks. `dist`: fill_scan's
// steps to the nearest correct pixel along the lattice directions, which need no walk.
__kernel void fill(__global const float* disp, __global const uchar* label, int lstride,
                   __global const ushort* dist, __global float* out, __global const int2* steps,
                   __global const int* lsteps, int max_r, float lo, float hi, int rows, int cols)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    int idx = y * cols + x, lidx = (y + 1) * lstride + x + 1;
    size_t plane = (size_t)rows * cols;
    uchar l = label[lidx];
    if (l == LABEL_CORRECT)
    {
        out[idx] = disp[idx];
        return;
    }
    float result = disp[idx];
    bool found = dist[4 * plane + idx] == 0 &&
                 left_edge_value(disp, label + lidx, dist, idx, plane, x, cols, lo, hi, &result);
    if (l == LABEL_MISMATCH && !found)
    {
        float v[16];
        int n = 0;
        for (int i = 0; i < 16; ++i)
        {
            int off;  // of the nearest correct pixel from idx, if any
            bool hit;
            if (i % 2 == 0)
            {
                int k = dist[(i / 2) * plane + idx];
                int2 st = steps[i * max_r];  // the direction's unit step (rint of dir * 1)
                hit = k > 0;
                off = k * (st.y * cols + st.x);
            }
            else
            {
                __global const int* ls = lsteps + i * max_r;
                int r = 0;
                while (WALK_ON(label[lidx + ls[r]])) ++r;
                hit = label[lidx + ls[r]] == LABEL_CORRECT;
                int2 st = steps[i * max_r + r];
                off = st.y * cols + st.x;
            }
            v[i] = hit ? disp[idx + off] : INFINITY;
            n += hit;
        }
#define CS(i, j)                                                                                   \
    {                                                                                              \
        float a_ = v[i], b_ = v[j];                                                                \
        v[i] = a_ < b_ ? a_ : b_;                                                                  \
        v[j] = a_ < b_ ? b_ : a_;                                                                  \
    }
        FILL_NET_16
#undef CS
        if (n > 0)
        {
            result = v[(n - 1) / 2];
            found = true;
        }
    }
    // Occlusion (or no correct pixel in any direction): the nearest correct pixel on the row,
    // left (direction 8) first, then right (direction 0).
    if (!found)
    {
        int kl = dist[4 * plane + idx], kr = dist[idx];
        if (kl > 0)
            result = disp[idx - kl];
        else if (kr > 0)
            result = disp[idx + kr];
    }
    out[idx] = result;
}

// The weighted median of n samples (value[i * stride], weight[i * stride]; a weight of 0 leaves
// a sample out) whose weights sum to `total` > 0 and whose values lie in [lo, hi]: read off a
// histogram of WMF_BINS bins of a power-of-two width over [lo, hi] (so that (v - lo) * inv is
// exact), interpolated linearly inside the bin where the weight crosses half, clamped to
// [lo, hi]. `stride`: the vector path keeps PIX_VEC pixels' samples interleaved.
inline float wmf_median(const float* value, const float* weight, int stride, int n, float total,
                        float lo, float hi)
{
    float width = 1.0f, inv = 1.0f;
    while (hi - lo + 1.0f > (float)WMF_BINS * width)
    {
        width *= 2.0f;
        inv *= 0.5f;
    }
    float hist[WMF_BINS];
    for (int b = 0; b < WMF_BINS; ++b) hist[b] = 0.0f;
    for (int i = 0; i < n; ++i)
    {
        float w = weight[i * stride];
        if (w > 0.0f) hist[min(WMF_BINS - 1, (int)((value[i * stride] - lo) * inv + 0.5f))] += w;
    }
    float mid = 0.5f * total, below = 0.0f;
    int b = 0;
    for (; b < WMF_BINS - 1 && below + hist[b] < mid; ++b) below += hist[b];
    float frac = hist[b] > 0.0f ? (mid - below) / hist[b] : 0.5f;
    float v = lo + width * ((float)b - 0.5f + frac);
    return v < lo ? lo : v > hi ? hi : v;
}

// weighted_median_fill's value at one pixel (x, y) not labelled correct.
inline float wmf_pixel(__global const float* disp, __global const uchar* image, int img_step,
                       __global const float* weights, int wstride, int step, float lowest, int x,
                       int y, int rows, int cols)
{
    __global const uchar* p = image + y * img_step + x * WMF_CN;
    const int h = WMF_TAPS / 2;
    float value[WMF_TAPS * WMF_TAPS], weight[WMF_TAPS * WMF_TAPS];
    float total = 0.0f, lo = INFINITY, hi = -INFINITY;
    int n = 0;
    for (int ky = -h; ky <= h; ++ky)
    {
        int yy = y + ky * step;
        bool rowIn = yy >= 0 && yy < rows;
        int yc = clamp(yy, 0, rows - 1);
        for (int kx = -h; kx <= h; ++kx)
        {
            if (kx * kx + ky * ky > WMF_RADIUS2) continue;  // the same for every work-item
            int xx = x + kx * step;
            int xc = clamp(xx, 0, cols - 1);
            float v = disp[yc * cols + xc];
            bool ok = rowIn && xx >= 0 && xx < cols && v >= lowest;
            __global const uchar* q = image + yc * img_step + xc * WMF_CN;
            int m = 0;
            for (int c = 0; c < WMF_CN; ++c) m = max(m, (int)abs_diff(p[c], q[c]));
            float w = ok ? weights[ky * ky + kx * kx] * weights[wstride + m] : 0.0f;
            value[n] = v;
            weight[n++] = w;
            total += w;
            lo = ok ? fmin(lo, v) : lo;
            hi = ok ? fmax(hi, v) : hi;
        }
    }
    if (!(total > 0.0f)) return disp[y * cols + x];
    return wmf_median(value, weight, 1, n, total, lo, hi);
}

#if defined(__clang__) && (PIX_VEC == 8 || PIX_VEC == 16)
// The vector path of weighted_median_fill (CPUs, where PoCL vectorizes explicit vectors only):
// PIX_VEC adjacent pixels whose windows lie inside the row at once (the others take wmf_pixel:
// a vector path with each lane's loads clamped measured slower), per lane the same float
// operations in the same order as wmf_pixel. Unaligned loads through clang's vector types.
#define WMF_VECTOR 1
typedef float wmf_floats_u __attribute__((ext_vector_type(PIX_VEC), aligned(4)));
typedef uchar wmf_pixels_u __attribute__((ext_vector_type(PIX_VEC * WMF_CN), aligned(1)));
#define WMF_SPREAD(c, s) c, c + s, c + 2 * s, c + 3 * s, c + 4 * s, c + 5 * s, c + 6 * s, c + 7 * s
#if PIX_VEC == 8
#define WMF_LANES(c) WMF_SPREAD(c, WMF_CN)
#else
#define WMF_LANES(c) WMF_SPREAD(c, WMF_CN), WMF_SPREAD(c + 8 * WMF_CN, WMF_CN)
#endif
// Channel c of PIX_VEC interleaved pixels `raw`, as ints.
#define WMF_CHANNEL(raw, c)                                                                        \
    __builtin_convertvector(__builtin_shufflevector(raw, raw, WMF_LANES(c)), PIX_INT)
// The colour weights of PIX_VEC largest channel differences m: row 1 of the host's weight table
// (wmfColourWeight of the C++ reference), computed with the same float operations instead of
// a lookup per lane: exp(-m / 10) as 2^-t, t = m log2(e) / 10, 2^-floor(t) from the exponent
// bits times a polynomial for 2^-frac(t).
inline PIX_FLOAT wmf_colour_weight(PIX_INT m)
{
    PIX_FLOAT t = PIX_CAT(convert_float, PIX_VEC)(m) * 0.14426950f;
    PIX_INT k = PIX_CAT(convert_int, PIX_VEC)(t);
    PIX_FLOAT f = t - PIX_CAT(convert_float, PIX_VEC)(k);
    PIX_FLOAT q = 0.0068591f * f - 0.0532567f;
    q = q * f + 0.2394617f;
    q = q * f - 0.6930609f;
    q = q * f + 1.0f;
    return q * PIX_CAT(as_float, PIX_VEC)((127 - k) << 23);
}

// The largest channel difference of PIX_VEC pixels' colours `p` and `q` (WMF_CN channels).
inline PIX_INT wmf_colour_diff(wmf_pixels_u p, wmf_pixels_u q)
{
    PIX_INT d = WMF_CHANNEL(p, 0) - WMF_CHANNEL(q, 0), m = max(d, -d);
#if WMF_CN == 3
    d = WMF_CHANNEL(p, 1) - WMF_CHANNEL(q, 1);
    m = max(m, max(d, -d));
    d = WMF_CHANNEL(p, 2) - WMF_CHANNEL(q, 2);
    m = max(m, max(d, -d));
#endif
    return m;
}

// The weighted medians of pixels x0 .. x0 + PIX_VEC - 1 of row y into out (those labelled
// correct keep their value).
inline void wmf_vector(__global const float* disp, __global const uchar* label,
                       __global const uchar* image, int img_step, __global const float* weights,
                       __global float* out, int step, float lowest, int x0, int y, int rows,
                       int cols)
{
    const int h = WMF_TAPS / 2;
    int n = 0;
    wmf_pixels_u p = *(__global const wmf_pixels_u*)(image + y * img_step + x0 * WMF_CN);
    PIX_FLOAT value[WMF_TAPS * WMF_TAPS], weight[WMF_TAPS * WMF_TAPS];
    PIX_FLOAT total = 0.0f, lo = INFINITY, hi = -INFINITY;
    for (int ky = -h; ky <= h; ++ky)
    {
        int yy = y + ky * step;
        PIX_INT rowIn = (PIX_INT)(yy >= 0 && yy < rows ? -1 : 0);
        int yc = clamp(yy, 0, rows - 1);
        for (int kx = -h; kx <= h; ++kx)
        {
            if (kx * kx + ky * ky > WMF_RADIUS2) continue;
            int xx = x0 + kx * step;
            PIX_FLOAT v = *(__global const wmf_floats_u*)(disp + yc * cols + xx);
            PIX_INT ok = rowIn & (v >= lowest);
            PIX_INT m = wmf_colour_diff(
                p, *(__global const wmf_pixels_u*)(image + yc * img_step + xx * WMF_CN));
            PIX_FLOAT w = ok ? weights[ky * ky + kx * kx] * wmf_colour_weight(m) : (PIX_FLOAT)0.0f;
            value[n] = v;
            weight[n++] = w;
            total += w;
            lo = ok ? fmin(lo, v) : lo;
            hi = ok ? fmax(hi, v) : hi;
        }
    }
    const float *values = (const float*)value, *ws = (const float*)weight;  // lane l at l
    for (int l = 0; l < PIX_VEC; ++l)
    {
        int idx = y * cols + x0 + l;
        out[idx] = label[idx] == LABEL_CORRECT || !(total[l] > 0.0f)
                       ? disp[idx]
                       : wmf_median(values + l, ws + l, PIX_VEC, n, total[l], lo[l], hi[l]);
    }
}
#endif

// The fill's values smoothed where they were guessed (Rhemann et al. 2011): a pixel not labelled
// correct takes the weighted median (wmf_median) of the samples `step` pixels apart in a disc
// around it (WMF_RADIUS2; those outside the image left out), each weighted by weights[ky^2 + kx^2]
// (its distance in samples, row 0 of the host's table) times weights[wstride + c] (c: the
// largest channel difference of its colour and the pixel's in `image`), so that a streak of the
// background's value across an object gives way to the object's own disparity. Values below
// `lowest` (no disparity) are left out; a window without any keeps the pixel's value. The same
// float operations in the same order as weightedMedianAt of the C++ reference; the sampling
// loop has no early exit (a sample outside the image or without a disparity weighs 0 and reads a
// clamped pixel), so that the work-items do not diverge in it. One work-item per PIX_VEC pixels
// of a row; one without a pixel to smooth only copies.
__kernel void weighted_median_fill(__global const float* disp, __global const uchar* label,
                                   __global const uchar* image, int img_step, int img_offset,
                                   __global const float* weights, int wstride, __global float* out,
                                   int step, float lowest, int rows, int cols)
{
    int x0 = get_global_id(0) * PIX_VEC, y = get_global_id(1);
    if (x0 >= cols || y >= rows) return;
    image += img_offset;
    const int x1 = min(x0 + PIX_VEC, cols);
    bool guessed = false;  // a pixel of the work-item is not labelled correct
    for (int x = x0; x < x1; ++x) guessed = guessed || label[y * cols + x] != LABEL_CORRECT;
#ifdef WMF_VECTOR
    const int reach = (WMF_TAPS / 2) * step;
    if (guessed && x0 >= reach && x0 + PIX_VEC - 1 + reach < cols)
    {
        wmf_vector(disp, label, image, img_step, weights, out, step, lowest, x0, y, rows, cols);
        return;
    }
#endif
    for (int x = x0; x < x1; ++x)
    {
        int idx = y * cols + x;
        out[idx] = !guessed || label[idx] == LABEL_CORRECT
                       ? disp[idx]
                       : wmf_pixel(disp, image, img_step, weights, wstride, step, lowest, x, y,
                                   rows, cols);
    }
}

// Median of the valid values of the (2R+1)^2 window, clipped at the image border (lower median
// for an even count). A pixel without a disparity keeps none.
// Branch-free, so that the work-items vectorize on CPUs and do not diverge on GPUs: the values
// outside the image or invalid become +inf, a fixed sorting network (Batcher's odd-even merge
// sort, the comparators of the unused top lanes dropped: +inf stays on top) sorts the window,
// and the n valid values are its first n: element (n - 1) / 2 is the same value the insertion
// sort of the C++ reference picks. tests/test_median_network.cpp proves that both networks
// sort every input (the 0-1 principle, all 2^9 and 2^25 inputs of zeros and ones).
// clang-format off
#define MEDIAN_NET_9 \
    CS(0,1) CS(2,3) CS(4,5) CS(6,7) CS(0,2) CS(1,3) CS(4,6) CS(5,7) CS(1,2) CS(5,6) CS(0,4) \
    CS(1,5) CS(2,6) CS(3,7) CS(2,4) CS(3,5) CS(1,2) CS(3,4) CS(5,6) CS(0,8) CS(4,8) CS(2,4) \
    CS(3,5) CS(6,8) CS(1,2) CS(3,4) CS(5,6) CS(7,8)
#define MEDIAN_NET_25 \
    CS(0,1) CS(2,3) CS(4,5) CS(6,7) CS(8,9) CS(10,11) CS(12,13) CS(14,15) CS(16,17) \
    CS(18,19) CS(20,21) CS(22,23) CS(0,2) CS(1,3) CS(4,6) CS(5,7) CS(8,10) CS(9,11) \
    CS(12,14) CS(13,15) CS(16,18) CS(17,19) CS(20,22) CS(21,23) CS(1,2) CS(5,6) CS(9,10) \
    CS(13,14) CS(17,18) CS(21,22) CS(0,4) CS(1,5) CS(2,6) CS(3,7) CS(8,12) CS(9,13) \
    CS(10,14) CS(11,15) CS(16,20) CS(17,21) CS(18,22) CS(19,23) CS(2,4) CS(3,5) CS(10,12) \
    CS(11,13) CS(18,20) CS(19,21) CS(1,2) CS(3,4) CS(5,6) CS(9,10) CS(11,12) CS(13,14) \
    CS(17,18) CS(19,20) CS(21,22) CS(0,8) CS(1,9) CS(2,10) CS(3,11) CS(4,12) CS(5,13) \
    CS(6,14) CS(7,15) CS(16,24) CS(4,8) CS(5,9) CS(6,10) CS(7,11) CS(20,24) CS(2,4) CS(3,5) \
    CS(6,8) CS(7,9) CS(10,12) CS(11,13) CS(18,20) CS(19,21) CS(22,24) CS(1,2) CS(3,4) \
    CS(5,6) CS(7,8) CS(9,10) CS(11,12) CS(13,14) CS(17,18) CS(19,20) CS(21,22) CS(23,24) \
    CS(0,16) CS(1,17) CS(2,18) CS(3,19) CS(4,20) CS(5,21) CS(6,22) CS(7,23) CS(8,24) \
    CS(8,16) CS(9,17) CS(10,18) CS(11,19) CS(12,20) CS(13,21) CS(14,22) CS(15,23) CS(4,8) \
    CS(5,9) CS(6,10) CS(7,11) CS(12,16) CS(13,17) CS(14,18) CS(15,19) CS(20,24) CS(2,4) \
    CS(3,5) CS(6,8) CS(7,9) CS(10,12) CS(11,13) CS(14,16) CS(15,17) CS(18,20) CS(19,21) \
    CS(22,24) CS(1,2) CS(3,4) CS(5,6) CS(7,8) CS(9,10) CS(11,12) CS(13,14) CS(15,16) \
    CS(17,18) CS(19,20) CS(21,22) CS(23,24)
// clang-format on
#define MEDIAN_N ((2 * MEDIAN_R + 1) * (2 * MEDIAN_R + 1))
#if MEDIAN_R == 1
#define MEDIAN_NET MEDIAN_NET_9
#else
#define MEDIAN_NET MEDIAN_NET_25
#endif
#define CS(i, j)                                                                                   \
    {                                                                                              \
        MEDIAN_T a_ = v[i], b_ = v[j];                                                             \
        v[i] = a_ < b_ ? a_ : b_;                                                                  \
        v[j] = a_ < b_ ? b_ : a_;                                                                  \
    }

// The median of the window of (x, y), one pixel; the CS network of MEDIAN_R on `v`.
#define MEDIAN_T float
inline float median_at(__global const float* src, int x, int y, int rows, int cols,
                       float invalid_below)
{
    float v[MEDIAN_N];
    int n = 0;
    for (int dy = -MEDIAN_R; dy <= MEDIAN_R; ++dy)
        for (int dx = -MEDIAN_R; dx <= MEDIAN_R; ++dx)
        {
            int yy = y + dy, xx = x + dx;
            bool inside = yy >= 0 && yy < rows && xx >= 0 && xx < cols;
            float val = src[clamp(yy, 0, rows - 1) * cols + clamp(xx, 0, cols - 1)];
            bool valid = inside && val >= invalid_below;
            v[(dy + MEDIAN_R) * (2 * MEDIAN_R + 1) + dx + MEDIAN_R] = valid ? val : INFINITY;
            n += valid ? 1 : 0;
        }
    MEDIAN_NET
    return v[(n - 1) / 2];
}

// One work-item per PIX_VEC pixels of a row (PIX_VEC > 1: CPUs, where PoCL vectorizes only
// explicit vectors; the same network on vectors, `?:` selecting per lane). Windows that reach
// the border take the one-pixel path.
__kernel void median(__global const float* src, __global float* dst, int rows, int cols,
                     int min_disp)
{
    int x0 = get_global_id(0) * PIX_VEC, y = get_global_id(1);
    if (x0 >= cols || y >= rows) return;
    float invalid_below = (float)min_disp - 0.5f;
#if PIX_VEC > 1
    if (x0 >= MEDIAN_R && x0 + PIX_VEC - 1 + MEDIAN_R < cols && y >= MEDIAN_R &&
        y + MEDIAN_R < rows)
    {
        PIX_FLOAT v[MEDIAN_N];  // in registers: the loops are unrolled, the network's indices
        PIX_INT n = 0;          // constant
#pragma unroll
        for (int dy = -MEDIAN_R; dy <= MEDIAN_R; ++dy)
#pragma unroll
            for (int dx = -MEDIAN_R; dx <= MEDIAN_R; ++dx)
            {
                PIX_FLOAT val = PIX_LOAD(0, src + (y + dy) * cols + x0 + dx);
                PIX_INT valid = val >= invalid_below;  // -1 or 0 per lane
                v[(dy + MEDIAN_R) * (2 * MEDIAN_R + 1) + dx + MEDIAN_R] =
                    valid ? val : (PIX_FLOAT)INFINITY;
                n -= valid;
            }
#undef MEDIAN_T
#define MEDIAN_T PIX_FLOAT
        MEDIAN_NET
        PIX_INT mid = (n - 1) / 2;
        PIX_FLOAT m = v[0];
#pragma unroll
        for (int i = 1; i < MEDIAN_N; ++i) m = mid == i ? v[i] : m;
        PIX_FLOAT c = PIX_LOAD(0, src + y * cols + x0);
        PIX_STORE(c < invalid_below ? c : m, 0, dst + y * cols + x0);
        return;
    }
#endif
    for (int x = x0; x < min(x0 + PIX_VEC, cols); ++x)
    {
        float c = src[y * cols + x];
        dst[y * cols + x] = c < invalid_below ? c : median_at(src, x, y, rows, cols, invalid_below);
    }
}

// Float pixels -> CV_16S (x16, rounded to nearest even) or CV_32F, into a possibly ROI output:
// sign * d for the disparities d of the range, `invalid` (pixels) for the others. Values outside
// [min_disp - 0.5, max_disp + 0.5] (and NaN, from weights gone wrong) count as invalid: no stage
// gives more than max_disp, the guard keeps the documented range. sign -1 gives the right view in
// the convention of OpenCV's right matchers.
inline bool out_of_range(float d, int min_disp, int max_disp)
{
    return !(d >= (float)min_disp - 0.5f && d <= (float)max_disp + 0.5f);
}

__kernel void to_disp16s(__global const float* src, __global uchar* dst, int dst_step,
                         int dst_offset, int rows, int cols, int min_disp, int max_disp, float sign,
                         int invalid)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    float d = src[y * cols + x];
    short v = out_of_range(d, min_disp, max_disp) ? (short)(invalid * 16)
                                                  : convert_short_sat_rte(sign * d * 16.0f);
    *(__global short*)(dst + dst_offset + y * dst_step + x * 2) = v;
}

__kernel void to_disp32f(__global const float* src, __global uchar* dst, int dst_step,
                         int dst_offset, int rows, int cols, int min_disp, int max_disp, float sign,
                         int invalid)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    float d = src[y * cols + x];
    *(__global float*)(dst + dst_offset + y * dst_step + x * 4) =
        out_of_range(d, min_disp, max_disp) ? (float)invalid : sign * d;
}
