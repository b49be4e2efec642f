// SPDX-License-Identifier: Apache-2.0
// Fused stages 1 + 3 + 4: the cost volume, the domain transform and the winner-takes-all in two
// kernels, so that the volume is written once and read back twice instead of the ten volume
// passes of the simple kernels (cost_volume.cl, domain_transform.cl, wta.cl; they stay the
// reference these kernels are tested against). Same operations in the same order as the simple
// kernels, contraction off: with float storage the disparities are identical.
//
//   cost_dt_horizontal   costs of a row computed on the fly, left-right pass, stored, then the
//                        right-left pass over what this work-item has just written (still hot)
//   dt_vertical_wta      top-bottom pass stored, bottom-top pass fused with the WTA over d:
//                        the final volume is never written
//   dt_vertical_wta_pipelined   the same for CPUs (LWS_K 1, COLUMN_LOCAL) over runs of
//                        columns, the top-bottom pass of the next column interleaved with the
//                        bottom-top pass of this one
//   pack_view            a view's channels and census in the 16-bit planes of the cost kernel
//   dt_horizontal_stored / dt_vertical_stored   the passes on the stored volume, for
//                        dtIterations > 1 (only the last iteration is fused with the WTA)
//
// Stored volume: cell (y, x, k) at (y*w + x)*NUM_DISP_PAD + k; NUM_DISP_PAD = NUM_DISP rounded
// up to VEC. Padded lanes repeat the last disparity's costs and never compete in the WTA.
// Work-item layout (the tuning is chosen per device in src/ocl/tuning.cpp): one work-group of
// LWS_K work-items per row (horizontal kernels) or per column (vertical kernels), holding all
// disparities; work-item l owns the groups of VEC disparities l, l + LWS_K, ... So at every step
// the work-items of a group touch one contiguous run of NUM_DISP_PAD cells: coalesced on GPUs
// (VEC 1, LWS_K 64), one stream of SIMD vectors per work-item on CPUs (VEC 16, LWS_K 1). The WTA
// reduces over d in local memory (LWS_K > 1) or in private memory (LWS_K = 1: no barriers).
//
// Options (-D), each with a default so the file compiles standalone:
//   CN, CENSUS_R   as in matching_cost.h                              default 3, 3
//   NUM_DISP       number of disparities D                            default 64
//   VEC            disparities per work-item vector (1, 2, 4, 8, 16)  default 4
//   LWS_K          work-items per row / column (power of 2)           default 16
//   SUBPIXEL       as in wta.cl                                       default 1
//   HALF_STORAGE   1: the stored volume is half precision (vload_half/vstore_half), 0: float
//   COLUMN_LOCAL   1: dt_vertical_wta keeps its column's top-bottom pass in local memory (an
//                  argument of rows * NUM_DISP_PAD cells) instead of writing it back to the
//                  volume: CPUs, where local memory is cached host memory      default 0
//   PREFETCH_ROWS  the vertical passes prefetch the cells this many rows ahead (0: none)
//                                                                              default 0
//   HALF_CONVERT   1: half storage converts whole vectors with clang's __fp16 vectors
//                  instead of vload_halfN / vstore_halfN (clang-based CPU compilers such as
//                  PoCL's; ignored by other compilers and for VEC 1)           default 0
//   WIDE_COST      1: the cost kernel computes two groups of 16 costs at once in 16-bit lanes
//                  (clang's 32-lane vectors; VEC 16, LWS_K 1; ignored otherwise)  default 0
//   PACK_VEC       cells per work-item of pack_view: 16 (clang-based CPU compilers: whole
//                  vectors) or 1                                              default 1
//   VPOPCNTW       1: the wide cost counts the census bits with x86's vpopcntw (AVX512_BITALG;
//                  the host must check the CPU has it)                        default 0
//   CONFIDENCE     1: dt_vertical_wta(_pipelined) take a last argument `peak_ratio_out` and
//                  write there each pixel's peak_ratio (matching_cost.h): the winner's cost
//                  against the runner-up's, as wta.cl does                    default 0
#pragma OPENCL FP_CONTRACT OFF

#include "matching_cost.h"
#include "pixel_vectors.h"

#ifndef NUM_DISP
#define NUM_DISP 64
#endif
#ifndef VEC
#define VEC 4
#endif
#ifndef LWS_K
#define LWS_K 16
#endif
#ifndef SUBPIXEL
#define SUBPIXEL 1
#endif
#ifndef HALF_STORAGE
#define HALF_STORAGE 0
#endif
#ifndef COLUMN_LOCAL
#define COLUMN_LOCAL 0
#endif
#ifndef PREFETCH_ROWS
#define PREFETCH_ROWS 0
#endif
#ifndef HALF_CONVERT
#define HALF_CONVERT 0
#endif
#ifndef WIDE_COST
#define WIDE_COST 0
#endif
#ifndef VPOPCNTW
#define VPOPCNTW 0
#endif
#ifndef PACK_VEC
#define PACK_VEC 1
#endif
#ifndef CONFIDENCE
#define CONFIDENCE 0
#endif

// The runner-up from the WTA's own pass: a lane of a work-item holds disparities VEC * LWS_K
// apart, so with VEC * LWS_K >= 3 at most one of them is the winner or a neighbour of it (the two
// neighbours are 2 apart), and the two smallest costs per lane give the runner-up
// (runner_up_lanes) without a second walk over the cells.
#define RUNNER_UP_LANES (CONFIDENCE && VEC * LWS_K >= 3)

#define NGROUPS      ((NUM_DISP + VEC - 1) / VEC)
#define NUM_DISP_PAD (NGROUPS * VEC)
#define NCHUNK       ((NGROUPS + LWS_K - 1) / LWS_K)

#define CAT_(a, b) a##b
#define CAT(a, b)  CAT_(a, b)

// floatV: VEC floats; LOADV/STOREV: group i (i*VEC elements) of a stored row.
#if VEC == 1
#define floatV float
#if HALF_STORAGE
#define LOADV(i, p)     vload_half(i, p)
#define STOREV(v, i, p) vstore_half(v, i, p)
#else
#define LOADV(i, p)     ((p)[i])
#define STOREV(v, i, p) ((p)[i] = (v))
#endif
#define LOAD_PRIV(p)        ((p)[0])
#define STORE_ROWC(v, i, p) ((p)[i] = (v))
#else
#define floatV CAT(float, VEC)
#if HALF_STORAGE
#if HALF_CONVERT && defined(__clang__)
// One vector conversion per group (vcvtps2ph / vcvtph2ps on x86): PoCL's vstore_half16 and
// vload_half16 convert in halves of 8 and re-assemble the vector, three extra instructions per
// group in the loops that are bound by their instruction count. Clang's __fp16 vectors with
// __builtin_convertvector round to nearest even, as vstore_half does; overloads for the two
// address spaces of the stored cells.
typedef __fp16 fp16V __attribute__((ext_vector_type(VEC)));
#define HALF_CONVERT_FNS(AS)                                                                       \
    inline __attribute__((overloadable, always_inline)) floatV load_halfv(size_t i,                \
                                                                          AS const half* p)        \
    {                                                                                              \
        return __builtin_convertvector(*((AS const fp16V*)p + i), floatV);                         \
    }                                                                                              \
    inline __attribute__((overloadable, always_inline)) void store_halfv(floatV v, size_t i,       \
                                                                         AS half* p)               \
    {                                                                                              \
        *((AS fp16V*)p + i) = __builtin_convertvector(v, fp16V);                                   \
    }
HALF_CONVERT_FNS(__global)
HALF_CONVERT_FNS(__local)
#undef HALF_CONVERT_FNS
#define LOADV(i, p)     load_halfv(i, p)
#define STOREV(v, i, p) store_halfv(v, i, p)
#else
#define LOADV(i, p)     CAT(vload_half, VEC)(i, p)
#define STOREV(v, i, p) CAT(vstore_half, VEC)(v, i, p)
#endif
#else
#define LOADV(i, p)     CAT(vload, VEC)(i, p)
#define STOREV(v, i, p) CAT(vstore, VEC)(v, i, p)
#endif
#define LOAD_PRIV(p)        CAT(vload, VEC)(0, p)
#define STORE_ROWC(v, i, p) CAT(vstore, VEC)(v, i, p)
#endif

// Per-lane argmin of the WTA: LANE_K are the lanes' offsets in a group, LESS a lane-wise
// comparison usable by PICK (vector select or scalar ?:).
#if VEC == 1
#define intV               int
#define LANE_K             0
#define LESS(a, b)         ((a) < (b))
#define OUTSIDE(k, lo, hi) ((k) < (lo) || (k) > (hi))
#define INSIDE(k, lo, hi)  ((k) >= (lo) && (k) <= (hi))
#define PICK(a, b, c)      ((c) ? (b) : (a))
#else
#define intV CAT(int, VEC)
#if VEC == 2
#define LANE_K ((int2)(0, 1))
#elif VEC == 4
#define LANE_K ((int4)(0, 1, 2, 3))
#elif VEC == 8
#define LANE_K ((int8)(0, 1, 2, 3, 4, 5, 6, 7))
#else
#define LANE_K ((int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#endif
#define LESS(a, b)         isless(a, b)
#define OUTSIDE(k, lo, hi) (((k) < (lo)) | ((k) > (hi)))
#define INSIDE(k, lo, hi)  (((k) >= (lo)) & ((k) <= (hi)))
#define PICK(a, b, c)      select(a, b, c)
// Minimum over the lanes by halving (float or int vectors).
#define HMIN2(v)           min((v).s0, (v).s1)
#define HMIN4(v)           HMIN2(min((v).lo, (v).hi))
#define HMIN8(v)           HMIN4(min((v).lo, (v).hi))
#define HMIN16(v)          HMIN8(min((v).lo, (v).hi))
#define HMIN               CAT(HMIN, VEC)
#endif

#if HALF_STORAGE
typedef half store_t;
#else
typedef float store_t;
#endif

#define DT_CELLS floatV
#include "dt_recursion.h"

// The groups of work-item `lid` in a work-group of LWS_K: lid, lid + LWS_K, ... (< NGROUPS).
#define FOR_GROUPS(c, g)                                                                           \
    _Pragma("unroll") for (int c = 0, g = lid; c < NCHUNK; ++c, g += LWS_K) if (g < NGROUPS)

// One step of the recursion for group cells `cur` from *prev (the neighbour's results) with
// weight w, kept in *prev and stored as group i of v.
inline __attribute__((always_inline)) void step_and_store(floatV cur, float w, floatV* prev,
                                                          size_t i, __global store_t* v)
{
    *prev = dt_step(cur, w, *prev);
    STOREV(*prev, i, v);
}

// One step of the recursion, in place, for this work-item's groups of the stored cells that
// start at group `at` of v (a row's cell x, or a column's row y).
inline __attribute__((always_inline)) void step_stored(floatV* prev, __global store_t* v, size_t at,
                                                       float w, int lid)
{
    FOR_GROUPS(c, g) step_and_store(LOADV(at + g, v), w, &prev[c], at + g, v);
}

// The same with the results in `out` (a row of dt_vertical_wta's column in local memory): the
// volume is only read.
inline __attribute__((always_inline)) void
step_into(floatV* prev, __global const store_t* v, size_t at, float w, int lid, __local floatV* out)
{
    FOR_GROUPS(c, g)
    {
        prev[c] = dt_step(LOADV(at + g, v), w, prev[c]);
        out[g] = prev[c];
    }
}

// One cell of pack_view: packed cell xp of row y.
inline void pack_cell(__global const uchar* src, int src_step, int src_offset,
                      __global const ulong* census, __global ushort* packed, int rows, int cols,
                      int mirror, int pad_l, int pstride, int xp, int y)
{
    int x = mirror ? cols - 1 - (xp - pad_l) : xp - pad_l;
    bool inside = x >= 0 && x < cols;
    size_t plane = (size_t)rows * pstride, i = (size_t)y * pstride + xp;
    __global const uchar* p = src + src_offset + y * src_step + x * CN;
    for (int ch = 0; ch < CN; ++ch) packed[ch * plane + i] = inside ? p[ch] : 0;
    ulong c = inside ? census[y * cols + x] : 0;
    for (int k = 0; k < 3; ++k) packed[(CN + k) * plane + i] = (ushort)(c >> (16 * k));
}

#if PACK_VEC == 16 && defined(__clang__)
#define PACK_WHOLE 1  // through pixel_vectors.h's types
#define PACK_REV(v)                                                                                \
    __builtin_shufflevector(v, v, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0)
#define PACK_STORE(k, v)                                                                           \
    (*(__global u16x16_u*)(packed + (k)*plane + i) = mirror ? PACK_REV(v) : (v))
#else
#define PACK_WHOLE 0
#endif

// One view packed for the cost: CN + 3 planes of rows of pstride ushorts: the channels (one
// plane each, 0..255) and the census code in three 16-bit words, padded with pad_l zero cells
// on the left and the rest of pstride on the right. The right view (mirror = 1) is stored
// mirrored: the matches x - d of VEC consecutive disparities are then VEC consecutive cells,
// one plain vector load each, even where some leave the image (group_cost replaces those
// lanes). The mirrored pair (flip(R), flip(L)) is the same two views with their roles swapped.
// 16-bit words let the CPU path (WIDE_COST) compute 32 costs per instruction.
// PACK_VEC cells per work-item. A run of 16 cells inside the image (most of them) is read and
// written as whole vectors: the channels de-interleaved by shuffles, the census words by shifts,
// reversed for the mirrored view; the other cells one by one.
__kernel void pack_view(__global const uchar* src, int src_step, int src_offset,
                        __global const ulong* census, __global ushort* packed, int rows, int cols,
                        int mirror, int pad_l, int pstride)
{
    int xp0 = get_global_id(0) * PACK_VEC, y = get_global_id(1);
    if (xp0 >= pstride || y >= rows) return;
#if PACK_WHOLE
    // the lowest image column of the run: cell xp0 + j is column xa + j, or xa + 15 - j mirrored
    int xa = mirror ? cols - 16 - (xp0 - pad_l) : xp0 - pad_l;
    if (xp0 + 16 <= pstride && xa >= 0 && xa + 16 <= cols)
    {
        size_t plane = (size_t)rows * pstride, i = (size_t)y * pstride + xp0;
        __global const uchar* p = src + src_offset + y * src_step + xa * CN;
#if CN == 3
        u8x48_u raw = *(__global const u8x48_u*)p;
        PACK_STORE(0, CHANNEL_OF_16(raw, 0, u16x16_u));
        PACK_STORE(1, CHANNEL_OF_16(raw, 1, u16x16_u));
        PACK_STORE(2, CHANNEL_OF_16(raw, 2, u16x16_u));
#else
        PACK_STORE(0, __builtin_convertvector(*(__global const u8x16_u*)p, u16x16_u));
#endif
        u64x16_u c = *(__global const u64x16_u*)(census + y * cols + xa);
        PACK_STORE(CN, __builtin_convertvector(c, u16x16_u));
        PACK_STORE(CN + 1, __builtin_convertvector(c >> 16, u16x16_u));
        PACK_STORE(CN + 2, __builtin_convertvector(c >> 32, u16x16_u));
        return;
    }
#endif
    for (int xp = xp0; xp < min(xp0 + PACK_VEC, pstride); ++xp)
        pack_cell(src, src_step, src_offset, census, packed, rows, cols, mirror, pad_l, pstride, xp,
                  y);
}

// A packed view: column 0 of row y in its planes (the right view's column 0 is its mirrored
// image's column cols - 1); plane k of cell x is at p + k * plane + x.
typedef struct
{
    __global const ushort* p;
    size_t plane;
} view_row;

inline view_row packed_row(__global const ushort* packed, int rows, int y, int pad_l, int pstride)
{
    view_row r = { packed + (size_t)y * pstride + pad_l, (size_t)rows * pstride };
    return r;
}

#define PLANE(v, k)        ((v).p + (k) * (v).plane)  // plane k of a view row
#define CENSUS_PLANE(v, k) PLANE(v, CN + (k))

// The cost of left cell xl against right cell xr.
inline float cost_of(view_row l, int xl, view_row r, int xr, float alpha)
{
    int sad = 0, ham = 0;
    for (int ch = 0; ch < CN; ++ch) sad += abs((int)PLANE(l, ch)[xl] - (int)PLANE(r, ch)[xr]);
    for (int k = 0; k < 3; ++k)
        ham += popcount((uint)(CENSUS_PLANE(l, k)[xl] ^ CENSUS_PLANE(r, k)[xr]));
    return MATCH_COST((float)sad, (float)ham, alpha);
}

// The cost of cost_volume.cl, computed the same way, for disparity index k (padded lanes take
// the last disparity) at column x, with the reference's handling of matches outside the image:
// the cell repeats the cost of the nearest column whose match is inside (slices with no match
// at all, |d| >= cols, read clamped pixels; never valid in the WTA). `r` is mirrored.
inline float lane_cost(view_row l, view_row r, int x, int k, int cols, int min_disp, float alpha)
{
    int d = min_disp + min(k, NUM_DISP - 1);
    int xl = min(max(x, max(d, 0)), min(cols - 1, cols - 1 + d));
    xl = clamp(xl, 0, cols - 1);
    int xr = cols - 1 - clamp(xl - d, 0, cols - 1);
    return cost_of(l, xl, r, xr, alpha);
}

// The left pixel at column x, read once for all the groups: channels and census words.
typedef struct
{
    ushort ch[3];
    ushort w[3];
} left_cell;

inline left_cell left_at(view_row l, int x)
{
    left_cell c;
#pragma unroll
    for (int ch = 0; ch < 3; ++ch) c.ch[ch] = ch < CN ? PLANE(l, ch)[x] : 0;
#pragma unroll
    for (int k = 0; k < 3; ++k) c.w[k] = CENSUS_PLANE(l, k)[x];
    return c;
}

#if VEC > 1
#define uintV CAT(uint, VEC)

// popcount(a) + popcount(b) per lane, bit-parallel: PoCL turns popcount() on a uint vector into
// one scalar popcnt per lane, while these are plain vector ops on every target. Counts of 2 bits,
// then of 4 bits (<= 4), which a and b then share (<= 8), then bytes (<= 16), then the lane
// (one multiply instead of two shift-adds).
inline uintV popcount2(uintV a, uintV b)
{
    a = a - ((a >> 1) & 0x55555555u);
    b = b - ((b >> 1) & 0x55555555u);
    uintV s =
        (a & 0x33333333u) + ((a >> 2) & 0x33333333u) + (b & 0x33333333u) + ((b >> 2) & 0x33333333u);
    s = (s & 0x0f0f0f0fu) + ((s >> 4) & 0x0f0f0f0fu);
    return (s * 0x01010101u) >> 24;  // the sum of the bytes in the top byte
}

// Lanes of a ushort plane as ints.
#define LOAD_WORDS(p)  CAT(convert_int, VEC)(CAT(vload, VEC)(0, p))
#define LOAD_UWORDS(p) CAT(convert_uint, VEC)(CAT(vload, VEC)(0, p))
#endif

#if VEC > 1
// Lanes whose match leaves the image (x - d outside [0, cols - 1]) take edge_lo / edge_hi.
inline __attribute__((always_inline)) floatV edge_fix(floatV cost, int x, int d_lo, int cols,
                                                      floatV edge_lo, floatV edge_hi)
{
    if (x - (d_lo + VEC - 1) < 0 || x - d_lo > cols - 1)
    {
        intV xm = x - (d_lo + LANE_K);
        cost = select(cost, edge_lo, xm < 0);
        cost = select(cost, edge_hi, xm > cols - 1);
    }
    return cost;
}
#endif

// The VEC costs of the group of disparities that starts at k_base, at column x. Every lane
// matches left x; in the mirrored right row the lanes' matches are VEC consecutive cells:
// vector loads and arithmetic (the same operations as cost_of, lane by lane). Lanes whose match
// leaves the image take `edge_lo` (the group's costs at x = 0, for matches left of the image)
// or `edge_hi` (at x = cols - 1, right of it): by the rule above those cells repeat exactly
// these costs. Padded lanes keep whatever finite cost their own d gives: they never compete in
// the WTA. `a`: the left pixel at x.
inline __attribute__((always_inline)) floatV group_cost(view_row l, view_row r, int x, int k_base,
                                                        int cols, int min_disp, float alpha,
                                                        floatV edge_lo, floatV edge_hi, left_cell a)
{
#if VEC > 1
    int d_lo = min_disp + k_base;
    int j = cols - 1 - x + d_lo;  // lane 0's match, mirrored; lane i's is j + i
    // |difference| of the channels as ints, by sign mask: PoCL's abs() and abs_diff() on
    // vectors split them into pairs of lanes
    intV sad = 0;
#pragma unroll
    for (int ch = 0; ch < CN; ++ch)
    {
        intV diff = (int)a.ch[ch] - LOAD_WORDS(PLANE(r, ch) + j), sign = diff >> 31;
        sad += (diff ^ sign) - sign;
    }
    // the census words: 0-15 and 16-31 as one 32-bit word, 32-47 as another
    uintV lo = (LOAD_UWORDS(CENSUS_PLANE(r, 0) + j) | (LOAD_UWORDS(CENSUS_PLANE(r, 1) + j) << 16)) ^
               ((uint)a.w[0] | ((uint)a.w[1] << 16));
    uintV hi = LOAD_UWORDS(CENSUS_PLANE(r, 2) + j) ^ (uint)a.w[2];
    uintV ham = popcount2(lo, hi);
    floatV fsad = CAT(convert_float, VEC)(sad);
    floatV fham = CAT(convert_float, VEC)(CAT(as_int, VEC)(ham));
    floatV cost = MATCH_COST(fsad, fham, alpha);
    return edge_fix(cost, x, d_lo, cols, edge_lo, edge_hi);
#else
    return lane_cost(l, r, x, k_base, cols, min_disp, alpha);
#endif
}

#if WIDE_COST && VEC == 16 && LWS_K == 1 && defined(__clang__)
#define WIDE_PAIRS 1
// Two groups' 32 costs at once in 16-bit lanes (clang's vectors of 32 ushorts: one AVX-512
// register; OpenCL's own stop at 16): the census popcount of three 16-bit words needs about
// 30 instructions for 32 lanes instead of 26 for 16 in 32-bit lanes, the SAD 8 instead of 11.
// The same integers as group_cost, so the same costs.
typedef ushort ushort32w __attribute__((ext_vector_type(32), aligned(2)));
typedef short short32w __attribute__((ext_vector_type(32)));
#define LO16(v) __builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
#define HI16(v)                                                                                    \
    __builtin_shufflevector(v, v, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31)
#define LOAD32(p) (*(__global const ushort32w*)(p))

#if VPOPCNTW && defined(__x86_64__) && defined(__AVX512BW__)
#define USE_VPOPCNTW 1
// The bit counts of 32 words in one instruction (AVX512_BITALG: Ice Lake and later, Zen 4)
// instead of the 9 of the bit-parallel sum; 30 -> 9 instructions for the three census words.
// Inline assembly, because the compiler may target an older CPU than the one it runs on (PoCL
// 3.1 compiles for skylake-avx512 on a Sapphire Rapids, and rejects -m options): the host
// enables this only after it has checked the CPU (ocl/tuning.cpp).
inline __attribute__((always_inline)) ushort32w popcount_words(ushort32w v)
{
    ushort32w r;
    __asm__("vpopcntw %1, %0" : "=v"(r) : "v"(v));
    return r;
}
#else
#define USE_VPOPCNTW 0
#endif

inline __attribute__((always_inline)) void group_cost_pair(view_row r, int x, int k_base, int cols,
                                                           int min_disp, float alpha, left_cell a,
                                                           floatV* c0, floatV* c1)
{
    int d_lo = min_disp + k_base;
    int j = cols - 1 - x + d_lo;
    short32w sad = 0;
#pragma unroll
    for (int ch = 0; ch < CN; ++ch)
    {
        short32w diff =
            (short)a.ch[ch] - __builtin_convertvector(LOAD32(PLANE(r, ch) + j), short32w);
        short32w sign = diff >> 15;
        sad += (diff ^ sign) - sign;
    }
    ushort32w s = 0;
#if USE_VPOPCNTW
#pragma unroll
    for (int k = 0; k < 3; ++k) s += popcount_words(LOAD32(CENSUS_PLANE(r, k) + j) ^ a.w[k]);
#else
#pragma unroll
    for (int k = 0; k < 3; ++k)
    {
        ushort32w v = LOAD32(CENSUS_PLANE(r, k) + j) ^ a.w[k];
        v = v - ((v >> 1) & (ushort)0x5555);
        s += (v & (ushort)0x3333) + ((v >> 2) & (ushort)0x3333);  // nibbles <= 12
    }
    s = (s & (ushort)0x0f0f) + ((s >> 4) & (ushort)0x0f0f);  // bytes <= 24
    s = (s * (ushort)0x0101) >> 8;                           // the word's sum
#endif
    *c0 = MATCH_COST(__builtin_convertvector(LO16(sad), float16),
                     __builtin_convertvector(LO16(s), float16), alpha);
    *c1 = MATCH_COST(__builtin_convertvector(HI16(sad), float16),
                     __builtin_convertvector(HI16(s), float16), alpha);
}
#else
#define WIDE_PAIRS 0
#endif

// The costs of the group at a border column x (0 or cols - 1), lane by lane.
inline floatV edge_cost(view_row l, view_row r, int x, int k_base, int cols, int min_disp,
                        float alpha)
{
    float c[VEC];
    for (int j = 0; j < VEC; ++j) c[j] = lane_cost(l, r, x, k_base + j, cols, min_disp, alpha);
    return LOAD_PRIV(c);
}

#if WIDE_PAIRS
// Column x of the left-right pass with the costs of two groups at a time (LWS_K 1: group g is
// chunk g); an odd last group computes a second one past the range (the host pads the right
// row for it) and drops it. `fix` (a constant at each call): some group's matches may leave
// the image at x, edge_fix applies.
inline __attribute__((always_inline)) void wide_step(view_row l, view_row r, int x, float wx,
                                                     int cols, int min_disp, float alpha,
                                                     const floatV* edge_lo, const floatV* edge_hi,
                                                     bool fix, floatV* prev, __global store_t* v)
{
    left_cell a = left_at(l, x);
    _Pragma("unroll") for (int g = 0; g < NGROUPS; g += 2)
    {
        floatV c0, c1;
        group_cost_pair(r, x, g * VEC, cols, min_disp, alpha, a, &c0, &c1);
        if (fix) c0 = edge_fix(c0, x, min_disp + g * VEC, cols, edge_lo[g], edge_hi[g]);
        step_and_store(c0, wx, &prev[g], (size_t)x * NGROUPS + g, v);
        if (g + 1 < NGROUPS)
        {
            if (fix)
                c1 =
                    edge_fix(c1, x, min_disp + (g + 1) * VEC, cols, edge_lo[g + 1], edge_hi[g + 1]);
            step_and_store(c1, wx, &prev[g + 1], (size_t)x * NGROUPS + g + 1, v);
        }
    }
}
#endif

// The left-right pass of cost_dt_horizontal from x = 1, the costs computed on the fly.
inline __attribute__((always_inline)) void
cost_left_right(view_row l, view_row r, __global const float* w, __global store_t* v, int cols,
                int min_disp, float alpha, int lid, const floatV* edge_lo, const floatV* edge_hi,
                floatV* prev)
{
#if WIDE_PAIRS
    // The columns [xa, xb) have every match of every group inside and run without edge_fix
    // (about a fifth of the loop's instructions, most of them scalar): edge_fix is a no-op for
    // every group iff x - (min_disp + NUM_DISP_PAD - 1) >= 0 and x - min_disp <= cols - 1.
    const int xa = clamp(min_disp + NUM_DISP_PAD - 1, 1, cols);
    const int xb = clamp(cols + min_disp, xa, cols);
    for (int x = 1; x < xa; ++x)
        wide_step(l, r, x, w[x], cols, min_disp, alpha, edge_lo, edge_hi, 1, prev, v);
    for (int x = xa; x < xb; ++x)
        wide_step(l, r, x, w[x], cols, min_disp, alpha, edge_lo, edge_hi, 0, prev, v);
    for (int x = xb; x < cols; ++x)
        wide_step(l, r, x, w[x], cols, min_disp, alpha, edge_lo, edge_hi, 1, prev, v);
#else
    for (int x = 1; x < cols; ++x)  // a group at a time
    {
        float wx = w[x];
        left_cell a = left_at(l, x);
        FOR_GROUPS(c, g)
        {
            floatV cur =
                group_cost(l, r, x, g * VEC, cols, min_disp, alpha, edge_lo[c], edge_hi[c], a);
            step_and_store(cur, wx, &prev[c], (size_t)x * NGROUPS + g, v);
        }
    }
#endif
}

// Right-left pass over a stored row of this work-item's groups, `prev` = the cells at cols-1.
inline void pass_right_left(__global store_t* v, __global const float* w, int cols, int lid,
                            floatV* prev)
{
    for (int x = cols - 2; x >= 0; --x) step_stored(prev, v, (size_t)x * NGROUPS, w[x + 1], lid);
}

// One work-group of LWS_K work-items per row; at every x they cover the row's NUM_DISP_PAD
// consecutive cells (coalesced on GPUs, one contiguous stream per row on CPUs).
// `volume` is only written before it is read, by the same work-item.
__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1))) void
cost_dt_horizontal(__global const ushort* restrict packed_left,
                   __global const ushort* restrict packed_right, int pad, int pstride,
                   __global const float* restrict w_hor, __global store_t* restrict volume,
                   int rows, int cols, int min_disp, float alpha)
{
    int lid = get_local_id(0), y = get_group_id(1);
    view_row l = packed_row(packed_left, rows, y, pad, pstride);
    view_row r = packed_row(packed_right, rows, y, pad, pstride);
    __global const float* w = w_hor + y * cols;
    __global store_t* v = volume + (size_t)y * cols * NUM_DISP_PAD;
    // the groups' costs at the border columns (group_cost's edge_lo, edge_hi; VEC 1: unused)
    floatV prev[NCHUNK], edge_lo[NCHUNK], edge_hi[NCHUNK];
    FOR_GROUPS(c, g)
    {
        edge_lo[c] = edge_cost(l, r, 0, g * VEC, cols, min_disp, alpha);
        edge_hi[c] = edge_cost(l, r, cols - 1, g * VEC, cols, min_disp, alpha);
        prev[c] = edge_lo[c];  // x = 0
        STOREV(prev[c], g, v);
    }
    cost_left_right(l, r, w, v, cols, min_disp, alpha, lid, edge_lo, edge_hi, prev);
    pass_right_left(v, w, cols, lid, prev);
}

__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1))) void
dt_horizontal_stored(__global store_t* volume, __global const float* w_hor, int rows, int cols)
{
    int lid = get_local_id(0), y = get_group_id(1);
    __global store_t* v = volume + (size_t)y * cols * NUM_DISP_PAD;
    __global const float* w = w_hor + y * cols;
    floatV prev[NCHUNK];
    FOR_GROUPS(c, g) prev[c] = LOADV(g, v);
    for (int x = 1; x < cols; ++x) step_stored(prev, v, (size_t)x * NGROUPS, w[x], lid);
    pass_right_left(v, w, cols, lid, prev);
}

// Prefetches the cells of a column's row y + PREFETCH_ROWS (at v + row * stride groups) and
// that row's weight into the cache before the top-bottom pass reads them: a column walk jumps
// a whole image row between two reads, which the hardware prefetchers do not follow (CPUs).
// Clang's __builtin_prefetch (a hint, no fault), since OpenCL's prefetch() is a no-op in PoCL.
// The cells go into L2 only (locality 2, prefetcht1 on x86): a few rows of a column in flight
// are more lines than L1's fill buffers hold.
inline __attribute__((always_inline)) void prefetch_row(__global const store_t* v,
                                                        __global const float* w_vert, int rows,
                                                        int cols, int x, int y, size_t stride)
{
#if PREFETCH_ROWS > 0 && defined(__clang__)
    int yy = y + PREFETCH_ROWS;
    if (yy < rows)
    {
        __global const char* pf = (__global const char*)(v + (size_t)yy * stride * VEC);
        for (int o = 0; o < NUM_DISP_PAD * (int)sizeof(store_t); o += 64)
            __builtin_prefetch(pf + o, 0, 2);
        __builtin_prefetch(w_vert + (size_t)yy * cols + x);  // one cache line a row as well
    }
#endif
}

// Row y of the top-bottom pass of column x (its cells at v, rows `stride` groups apart) for
// this work-item's groups: the results in prev and back in the volume (tb_row_stored) or in
// row y of `column` (tb_row_local: dt_vertical_wta's column in local memory, rows x NGROUPS
// vectors; the volume only read). Row 0 keeps its cells.
inline __attribute__((always_inline)) void tb_row_stored(floatV* prev, __global store_t* v,
                                                         __global const float* w_vert, int rows,
                                                         int cols, int x, int y, int lid)
{
    if (y == 0)
    {
        FOR_GROUPS(c, g) prev[c] = LOADV(g, v);
        return;
    }
    const size_t stride = (size_t)cols * NGROUPS;
    float wy = w_vert[y * cols + x];
    prefetch_row(v, w_vert, rows, cols, x, y, stride);
    step_stored(prev, v, y * stride, wy, lid);
}

inline __attribute__((always_inline)) void tb_row_local(floatV* prev, __global const store_t* v,
                                                        __global const float* w_vert, int rows,
                                                        int cols, int x, int y, int lid,
                                                        __local floatV* column)
{
    if (y == 0)
    {
        FOR_GROUPS(c, g) column[g] = prev[c] = LOADV(g, v);
        return;
    }
    const size_t stride = (size_t)cols * NGROUPS;
    float wy = w_vert[y * cols + x];
    prefetch_row(v, w_vert, rows, cols, x, y, stride);
    step_into(prev, v, y * stride, wy, lid, column + y * NGROUPS);
}

// Both vertical passes of one column on the stored volume (dtIterations > 1).
__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1))) void
dt_vertical_stored(__global store_t* volume, __global const float* w_vert, int rows, int cols)
{
    int lid = get_local_id(0), x = get_group_id(1);
    size_t stride = (size_t)cols * NGROUPS;
    __global store_t* v = volume + (size_t)x * NUM_DISP_PAD;
    floatV prev[NCHUNK];
    for (int y = 0; y < rows; ++y) tb_row_stored(prev, v, w_vert, rows, cols, x, y, lid);
    for (int y = rows - 2; y >= 0; --y)
        step_stored(prev, v, y * stride, w_vert[(y + 1) * cols + x], lid);
}

// ---- the bottom-top pass fused with the winner-takes-all over d ----------------------------

// One group g's cells into a work-item's lane-wise first minimum (wta_cost, wta_k; k increases
// with the groups); `masked`: some lanes' matches leave the image (or are padding) and must
// not compete.
inline __attribute__((always_inline)) void wta_lanes(floatV cells, int g, bool masked, int k0,
                                                     int k1, floatV* wta_cost, intV* wta_k,
                                                     floatV* wta_second)
{
    intV k = g * VEC + LANE_K;
    floatV cost = masked ? PICK(cells, (floatV)INFINITY, OUTSIDE(k, k0, k1)) : cells;
#if RUNNER_UP_LANES
    *wta_second = fmin(*wta_second, fmax(*wta_cost, cost));  // the lane's second smallest
#endif
    intV better = LESS(cost, *wta_cost);
    *wta_cost = PICK(*wta_cost, cost, better);
    *wta_k = PICK(*wta_k, k, better);
}

// The first minimum over the lanes of a lane-wise WTA: the smallest cost, then the smallest k
// among the lanes that have it (ties go to the smallest k, as in wta.cl). Returns k, its cost
// in *best_cost.
inline __attribute__((always_inline)) int lane_winner(floatV wta_cost, intV wta_k, float* best_cost)
{
#if VEC == 1
    *best_cost = wta_cost;
    return wta_k;
#else
    *best_cost = HMIN(wta_cost);
    return HMIN(PICK((intV)NUM_DISP, wta_k, wta_cost == *best_cost));
#endif
}

// The runner-up of the WTA (peak_ratio) over this work-item's groups `cells` of a row: the
// smallest cost among the disparities of [k0, k1] at least two from the winner `best`.
inline __attribute__((always_inline)) float runner_up(const floatV* cells, int lid, int k0, int k1,
                                                      int best)
{
    floatV lane_min = INFINITY;
    FOR_GROUPS(c, g)
    {
        intV k = g * VEC + LANE_K;
        floatV cost =
            PICK(cells[c], (floatV)INFINITY, OUTSIDE(k, k0, k1) | INSIDE(k, best - 1, best + 1));
        lane_min = PICK(lane_min, cost, LESS(cost, lane_min));
    }
#if VEC == 1
    return lane_min;
#else
    return HMIN(lane_min);
#endif
}

// runner_up from the lane-wise WTA (RUNNER_UP_LANES): per lane its smallest cost, or its second
// smallest where the smallest is the winner or a neighbour of it (at most one of the lane's
// disparities is, and the winner is the first of its lane's minima: the same value as
// runner_up's).
inline __attribute__((always_inline)) float runner_up_lanes(floatV wta_cost, intV wta_k,
                                                            floatV wta_second, int best)
{
    floatV lane_min = PICK(wta_cost, wta_second, INSIDE(wta_k, best - 1, best + 1));
#if VEC == 1
    return lane_min;
#else
    return HMIN(lane_min);
#endif
}

// What the WTA of a row keeps: the row's cells (the parabola's neighbours) and, with several
// work-items per column, the work-group's reductions. LWS_K 1: private memory, the cells as
// vectors (one aligned store per group: PoCL splits vstoreN to a float array into pieces);
// else local memory, declared by the kernel (the host counts its size, ocl::columnInLocal).
#if LWS_K == 1
typedef struct
{
    floatV row[NGROUPS];
} wta_scratch;
#define WTA_SPACE
#else
typedef struct
{
    float row[NUM_DISP_PAD];
    float red_cost[LWS_K];
    int red_k[LWS_K];
} wta_scratch;
#define WTA_SPACE __local
#endif

inline __attribute__((always_inline)) void store_row(WTA_SPACE wta_scratch* s, floatV cells, int g)
{
#if LWS_K == 1
    s->row[g] = cells;
#else
    STORE_ROWC(cells, g, s->row);
#endif
}

#if LWS_K > 1
// The work-group's winner from each work-item's (cost, k) by halving in local memory: the
// smallest cost, then the smallest k. Returns k to every work-item, its cost in *best_cost.
inline int group_winner(int lid, float cost, int k, __local wta_scratch* s, float* best_cost)
{
    s->red_cost[lid] = cost;
    s->red_k[lid] = k;
    barrier(CLK_LOCAL_MEM_FENCE);
    for (int h = LWS_K / 2; h > 0; h >>= 1)
    {
        if (lid < h)
        {
            float oc = s->red_cost[lid + h];
            int ok = s->red_k[lid + h];
            if (oc < s->red_cost[lid] || (oc == s->red_cost[lid] && ok < s->red_k[lid]))
            {
                s->red_cost[lid] = oc;
                s->red_k[lid] = ok;
            }
        }
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    *best_cost = s->red_cost[0];
    return s->red_k[0];
}

// The work-group's minimum of each work-item's v, to every work-item.
inline float group_min(int lid, float v, __local wta_scratch* s)
{
    barrier(CLK_LOCAL_MEM_FENCE);  // red_cost[0] has been read by every work-item
    s->red_cost[lid] = v;
    barrier(CLK_LOCAL_MEM_FENCE);
    for (int h = LWS_K / 2; h > 0; h >>= 1)
    {
        if (lid < h && s->red_cost[lid + h] < s->red_cost[lid])
            s->red_cost[lid] = s->red_cost[lid + h];
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    return s->red_cost[0];
}
#endif

// A row of a column's top-bottom pass, which the bottom-top pass steps from: in the column in
// local memory (COLUMN_LOCAL, vectors) or in the volume (stored cells).
#if COLUMN_LOCAL
typedef __local const floatV* tb_row_t;
inline floatV tb_cells(tb_row_t tb, int g)
{
    return tb[g];
}
#else
typedef __global const store_t* tb_row_t;
inline floatV tb_cells(tb_row_t tb, int g)
{
    return LOADV(g, tb);
}
#endif

// The bottom-top step of row y's groups of this work-item (`step`: not on row rows - 1, which
// keeps its top-bottom cells, as the simple pass) from row y + 1's cells in prev, kept for the
// parabola and into the lane-wise WTA. `step` and `masked` are constants at every call.
inline __attribute__((always_inline)) void
bt_wta_groups(floatV* prev, tb_row_t tb, float wy, bool step, bool masked, int lid, int k0, int k1,
              WTA_SPACE wta_scratch* s, floatV* wta_cost, intV* wta_k, floatV* wta_second)
{
    FOR_GROUPS(c, g)
    {
        if (step) prev[c] = dt_step(tb_cells(tb, g), wy, prev[c]);
        store_row(s, prev[c], g);
        wta_lanes(prev[c], g, masked, k0, k1, wta_cost, wta_k, wta_second);
    }
}

// Row y of a column: the bottom-top step (`step`: y < rows - 1) from row y + 1's cells in
// `prev` with row y's top-bottom cells `tb`, fused with the WTA over d of the disparities
// [k0, k1] whose match is inside the image (`interior`: all of them, no padding). Returns row
// y's disparity to every work-item, its peak ratio in *ratio (CONFIDENCE; else 0).
inline __attribute__((always_inline)) float bt_wta_row(floatV* prev, tb_row_t tb, float wy,
                                                       bool step, bool interior, int lid, int k0,
                                                       int k1, int min_disp,
                                                       WTA_SPACE wta_scratch* s, float* ratio)
{
    floatV wta_cost = INFINITY, wta_second = INFINITY;
    intV wta_k = NUM_DISP;
    // uniform over the column: loops without the mask or the step where they are not needed
    if (interior && step)
        bt_wta_groups(prev, tb, wy, 1, 0, lid, k0, k1, s, &wta_cost, &wta_k, &wta_second);
    else if (interior)
        bt_wta_groups(prev, tb, wy, 0, 0, lid, k0, k1, s, &wta_cost, &wta_k, &wta_second);
    else if (step)
        bt_wta_groups(prev, tb, wy, 1, 1, lid, k0, k1, s, &wta_cost, &wta_k, &wta_second);
    else
        bt_wta_groups(prev, tb, wy, 0, 1, lid, k0, k1, s, &wta_cost, &wta_k, &wta_second);
    float best_cost;
    int best = lane_winner(wta_cost, wta_k, &best_cost);
    (void)wta_second;
#if LWS_K > 1
    best = group_winner(lid, best_cost, best, s, &best_cost);
#endif
    *ratio = 0.0f;
#if CONFIDENCE
#if RUNNER_UP_LANES
    float second = runner_up_lanes(wta_cost, wta_k, wta_second, best);
#else
    float second = runner_up(prev, lid, k0, k1, best);
#endif
#if LWS_K > 1
    second = group_min(lid, second, s);
#endif
    *ratio = peak_ratio(best_cost, second);
#endif
    WTA_SPACE const float* cells = (WTA_SPACE const float*)s->row;
    return wta_disparity(min_disp, best, k0, k1, cells[max(best - 1, k0)], best_cost,
                         cells[min(best + 1, k1)], SUBPIXEL);
}

__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1))) void
dt_vertical_wta(__global store_t* volume, __global const float* w_vert, __global float* disp,
                int rows, int cols, int min_disp
#if COLUMN_LOCAL
                ,
                __local floatV* column
#endif
#if CONFIDENCE
                ,
                __global float* peak_ratio_out
#endif
)
{
    int lid = get_local_id(0), x = get_group_id(1);
    // Disparities whose match lies inside the right image; the same for every row of the column.
    int k0 = max(0, x - (cols - 1) - min_disp), k1 = min(NUM_DISP - 1, x - min_disp);
    if (k0 > k1)
    {  // uniform over the work-group: nothing of this column is ever used
        for (int y = lid; y < rows; y += LWS_K)
        {
            disp[y * cols + x] = (float)(min_disp - 1);
#if CONFIDENCE
            peak_ratio_out[y * cols + x] = 0.0f;
#endif
        }
        return;
    }
    __global store_t* v = volume + (size_t)x * NUM_DISP_PAD;
    // Every lane of every group is a disparity whose match is inside the image (most columns).
    const bool interior = NUM_DISP_PAD == NUM_DISP && k0 == 0 && k1 == NUM_DISP - 1;
    floatV prev[NCHUNK];
#if COLUMN_LOCAL
    // Top-bottom into local memory, as floats (no conversions: the pass is bound by its
    // instruction count once the volume's reads are prefetched): each work-item reads back only
    // its own groups, so no barrier; the volume is only read.
    for (int y = 0; y < rows; ++y) tb_row_local(prev, v, w_vert, rows, cols, x, y, lid, column);
    tb_row_t tb = column;
    const size_t tb_stride = NGROUPS;  // vectors
#else
    for (int y = 0; y < rows; ++y) tb_row_stored(prev, v, w_vert, rows, cols, x, y, lid);
    tb_row_t tb = v;
    const size_t tb_stride = (size_t)cols * NUM_DISP_PAD;  // cells
#endif
#if LWS_K == 1
    wta_scratch s;
#else
    __local wta_scratch s;
#endif
    for (int y = rows - 1; y >= 0; --y)  // bottom-top, fused with the WTA of row y
    {
        const bool step = y < rows - 1;
        float wy = step ? w_vert[(y + 1) * cols + x] : 0.0f, ratio;
        float d = bt_wta_row(prev, tb + y * tb_stride, wy, step, interior, lid, k0, k1, min_disp,
                             &s, &ratio);
        if (lid == 0)
        {
            disp[y * cols + x] = d;
#if CONFIDENCE
            peak_ratio_out[y * cols + x] = ratio;
#endif
        }
#if LWS_K > 1
        barrier(CLK_LOCAL_MEM_FENCE);  // s is rewritten for the next row
#endif
    }
}

#if LWS_K == 1 && COLUMN_LOCAL
// dt_vertical_wta for CPUs (one work-item per column, the column in local memory), software-
// pipelined over `cols_per_item` adjacent columns: the top-bottom pass of column x + 1 runs in
// the same loop as the bottom-top pass and WTA of column x, into the other of two local
// columns. The top-bottom pass waits on the volume's reads (one column walk, at the copy rate),
// the bottom-top pass and WTA on arithmetic; interleaved, each fills the other's stalls. The
// same operations on the same cells as dt_vertical_wta, so the same disparities.
// One work-item per `cols_per_item` columns (FusedTuning::columnsPerItem); `columns`: two local
// columns of rows x NGROUPS vectors.
__kernel __attribute__((reqd_work_group_size(1, 1, 1))) void
dt_vertical_wta_pipelined(__global const store_t* volume, __global const float* w_vert,
                          __global float* disp, int rows, int cols, int min_disp, int cols_per_item,
                          __local floatV* columns
#if CONFIDENCE
                          ,
                          __global float* peak_ratio_out
#endif
)
{
    int x0 = get_group_id(1) * cols_per_item, x_end = min(cols, x0 + cols_per_item);
    if (x0 >= cols) return;
    const size_t column = (size_t)rows * NGROUPS;
    floatV tb[NGROUPS], bt[NGROUPS];
    wta_scratch s;
    for (int y = 0; y < rows; ++y)
        tb_row_local(tb, volume + (size_t)x0 * NUM_DISP_PAD, w_vert, rows, cols, x0, y, 0, columns);
    for (int x = x0; x < x_end; ++x)
    {
        __local const floatV* col = columns + ((x - x0) & 1) * column;
        __local floatV* next = columns + ((x - x0 + 1) & 1) * column;
        const bool has_next = x + 1 < x_end;
        // Disparities whose match lies inside the right image; the same for every row.
        int k0 = max(0, x - (cols - 1) - min_disp), k1 = min(NUM_DISP - 1, x - min_disp);
        const bool interior = NUM_DISP_PAD == NUM_DISP && k0 == 0 && k1 == NUM_DISP - 1;
        _Pragma("unroll") for (int g = 0; g < NGROUPS; ++g) bt[g] = col[(rows - 1) * NGROUPS + g];
        for (int i = 0; i < rows; ++i)
        {
            if (has_next)
                tb_row_local(tb, volume + (size_t)(x + 1) * NUM_DISP_PAD, w_vert, rows, cols, x + 1,
                             i, 0, next);
            int y = rows - 1 - i;
            float ratio = 0.0f;
            if (k0 > k1)  // nothing of this column is ever used
                disp[y * cols + x] = (float)(min_disp - 1);
            else
                disp[y * cols + x] =
                    bt_wta_row(bt, col + y * NGROUPS, i > 0 ? w_vert[(y + 1) * cols + x] : 0.0f,
                               i > 0, interior, 0, k0, k1, min_disp, &s, &ratio);
#if CONFIDENCE
            peak_ratio_out[y * cols + x] = ratio;
#endif
        }
    }
}
#endif
