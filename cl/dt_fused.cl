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

// The cells of a column's row yy (at v + yy * stride groups) into the cache, PREFETCH_ROWS rows
// before the top-bottom pass reads them: a column walk jumps a whole image row between two
// reads, which the hardware prefetchers do not follow (CPUs). Clang's __builtin_prefetch
// (a hint, no fault), since OpenCL's prefetch() is a no-op in PoCL. The cells are prefetched
// into L2 only (locality 2, prefetcht1 on x86): 16 rows of a column are 64 lines in flight, more
// than L1's fill buffers hold (13-13.5 instead of 15 ms per view at 1242x375/128).
#if PREFETCH_ROWS > 0 && defined(__clang__)
#define PREFETCH_ROW(v, yy, rows, stride)                                                     \
    if ((yy) < (rows))                                                                        \
    {                                                                                         \
        __global const char* pf = (__global const char*)((v) + (size_t)(yy) * (stride) * VEC); \
        for (int o = 0; o < NUM_DISP_PAD * (int)sizeof(store_t); o += 64)                     \
            __builtin_prefetch(pf + o, 0, 2);                                                 \
    }
// The column's weight of row yy: one cache line a row as well.
#define PREFETCH_WEIGHT(w, yy, rows, cols, x)                                                 \
    if ((yy) < (rows)) __builtin_prefetch((w) + (size_t)(yy) * (cols) + (x));
#else
#define PREFETCH_ROW(v, yy, rows, stride)
#define PREFETCH_WEIGHT(w, yy, rows, cols, x)
#endif

#define NGROUPS ((NUM_DISP + VEC - 1) / VEC)
#define NUM_DISP_PAD (NGROUPS * VEC)
#define NCHUNK ((NGROUPS + LWS_K - 1) / LWS_K)

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)

// floatV: VEC floats; LOADV/STOREV: group i (i*VEC elements) of a stored row.
#if VEC == 1
#define floatV float
#if HALF_STORAGE
#define LOADV(i, p) vload_half(i, p)
#define STOREV(v, i, p) vstore_half(v, i, p)
#else
#define LOADV(i, p) ((p)[i])
#define STOREV(v, i, p) ((p)[i] = (v))
#endif
#define LOAD_PRIV(p) ((p)[0])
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
#define HALF_CONVERT_FNS(AS)                                                                  \
    inline __attribute__((overloadable, always_inline)) floatV load_halfv(size_t i,          \
                                                                          AS const half* p)   \
    {                                                                                         \
        return __builtin_convertvector(*((AS const fp16V*)p + i), floatV);                    \
    }                                                                                         \
    inline __attribute__((overloadable, always_inline)) void store_halfv(floatV v, size_t i, \
                                                                         AS half* p)          \
    {                                                                                         \
        *((AS fp16V*)p + i) = __builtin_convertvector(v, fp16V);                              \
    }
HALF_CONVERT_FNS(__global)
HALF_CONVERT_FNS(__local)
#undef HALF_CONVERT_FNS
#define LOADV(i, p) load_halfv(i, p)
#define STOREV(v, i, p) store_halfv(v, i, p)
#else
#define LOADV(i, p) CAT(vload_half, VEC)(i, p)
#define STOREV(v, i, p) CAT(vstore_half, VEC)(v, i, p)
#endif
#else
#define LOADV(i, p) CAT(vload, VEC)(i, p)
#define STOREV(v, i, p) CAT(vstore, VEC)(v, i, p)
#endif
#define LOAD_PRIV(p) CAT(vload, VEC)(0, p)
#define STORE_ROWC(v, i, p) CAT(vstore, VEC)(v, i, p)
#endif

// Per-lane argmin of the WTA: LANE_K are the lanes' offsets in a group, LESS a lane-wise
// comparison usable by PICK (vector select or scalar ?:).
#if VEC == 1
#define intV int
#define LANE_K 0
#define LESS(a, b) ((a) < (b))
#define OUTSIDE(k, lo, hi) ((k) < (lo) || (k) > (hi))
#define INSIDE(k, lo, hi) ((k) >= (lo) && (k) <= (hi))
#define PICK(a, b, c) ((c) ? (b) : (a))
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
#define LESS(a, b) isless(a, b)
#define OUTSIDE(k, lo, hi) (((k) < (lo)) | ((k) > (hi)))
#define INSIDE(k, lo, hi) (((k) >= (lo)) & ((k) <= (hi)))
#define PICK(a, b, c) select(a, b, c)
// Minimum over the lanes by halving (float or int vectors).
#define HMIN2(v) min((v).s0, (v).s1)
#define HMIN4(v) HMIN2(min((v).lo, (v).hi))
#define HMIN8(v) HMIN4(min((v).lo, (v).hi))
#define HMIN16(v) HMIN8(min((v).lo, (v).hi))
#define HMIN CAT(HMIN, VEC)
#endif

// The runner-up of the WTA (peak_ratio): the lane-wise minimum, into `lane_min`, of one group's
// cells `cells` (group g) over the disparities of [k0, k1] at least two from the winner `best`;
// HMIN_OF: the minimum over the lanes.
#define RUNNER_UP_GROUP(cells, g, lane_min, k0, k1, best)                                     \
    {                                                                                         \
        intV k = (g) * VEC + LANE_K;                                                          \
        floatV cost = PICK(cells, (floatV)INFINITY,                                           \
                           OUTSIDE(k, k0, k1) | INSIDE(k, (best) - 1, (best) + 1));           \
        lane_min = PICK(lane_min, cost, LESS(cost, lane_min));                                \
    }
#if VEC == 1
#define HMIN_OF(v) (v)
#else
#define HMIN_OF(v) HMIN(v)
#endif

#if HALF_STORAGE
typedef half store_t;
#else
typedef float store_t;
#endif

#if VEC == 2
#define REV_IDX 1, 0
#elif VEC == 4
#define REV_IDX 3, 2, 1, 0
#elif VEC == 8
#define REV_IDX 7, 6, 5, 4, 3, 2, 1, 0
#elif VEC == 16
#define REV_IDX 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0
#endif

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
#define PACK_REV(v)                                                                           \
    __builtin_shufflevector(v, v, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0)
#define PACK_STORE(k, v)                                                                      \
    (*(__global u16x16_u*)(packed + (k) * plane + i) = mirror ? PACK_REV(v) : (v))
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
        pack_cell(src, src_step, src_offset, census, packed, rows, cols, mirror, pad_l, pstride,
                  xp, y);
}

// A packed view: column 0 of row y in its planes (the right view's column 0 is its mirrored
// image's column cols - 1); plane k of cell x is at p + k * plane + x.
typedef struct
{
    __global const ushort* p;
    size_t plane;
} view_row;

inline view_row packed_row(__global const ushort* packed, int rows, int y, int pad_l,
                           int pstride)
{
    view_row r = { packed + (size_t)y * pstride + pad_l, (size_t)rows * pstride };
    return r;
}

#define PLANE(v, k) ((v).p + (k) * (v).plane)  // plane k of a view row
#define CENSUS_PLANE(v, k) PLANE(v, CN + (k))

// The cost of left cell xl against right cell xr.
inline float cost_of(view_row l, int xl, view_row r, int xr, float alpha)
{
    int sad = 0, ham = 0;
    for (int ch = 0; ch < CN; ++ch) sad += abs((int)PLANE(l, ch)[xl] - (int)PLANE(r, ch)[xr]);
    for (int k = 0; k < 3; ++k) ham += popcount((uint)(CENSUS_PLANE(l, k)[xl] ^ CENSUS_PLANE(r, k)[xr]));
    return MATCH_COST((float)sad, (float)ham, alpha);
}

// The cost of cost_volume.cl, computed the same way, for disparity index k (padded lanes take
// the last disparity) at column x, with the reference's handling of matches outside the image:
// the cell repeats the cost of the nearest column whose match is inside (slices with no match
// at all, |d| >= cols, read clamped pixels; never valid in the WTA). `r` is mirrored.
inline float lane_cost(view_row l, view_row r, int x, int k, int cols, int min_disp,
                       float alpha)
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
    uintV s = (a & 0x33333333u) + ((a >> 2) & 0x33333333u) + (b & 0x33333333u) +
              ((b >> 2) & 0x33333333u);
    s = (s & 0x0f0f0f0fu) + ((s >> 4) & 0x0f0f0f0fu);
    return (s * 0x01010101u) >> 24;  // the sum of the bytes in the top byte
}

// Lanes of a ushort plane as ints.
#define LOAD_WORDS(p) CAT(convert_int, VEC)(CAT(vload, VEC)(0, p))
#define LOAD_UWORDS(p) CAT(convert_uint, VEC)(CAT(vload, VEC)(0, p))
#endif

// Lanes whose match leaves the image (x - d outside [0, cols - 1]) take edge_lo / edge_hi.
#define EDGE_FIX(cost, x, d_lo, cols, edge_lo, edge_hi)                                       \
    if ((x) - ((d_lo) + VEC - 1) < 0 || (x) - (d_lo) > (cols) - 1)                            \
    {                                                                                         \
        intV xm = (x) - ((d_lo) + LANE_K);                                                    \
        cost = select(cost, edge_lo, xm < 0);                                                 \
        cost = select(cost, edge_hi, xm > (cols) - 1);                                        \
    }

// The VEC costs of the group of disparities that starts at k_base, at column x. Every lane
// matches left x; in the mirrored right row the lanes' matches are VEC consecutive cells:
// vector loads and arithmetic (the same operations as cost_of, lane by lane). Lanes whose match
// leaves the image take `edge_lo` (the group's costs at x = 0, for matches left of the image)
// or `edge_hi` (at x = cols - 1, right of it): by the rule above those cells repeat exactly
// these costs. Padded lanes keep whatever finite cost their own d gives: they never compete in
// the WTA. `a`: the left pixel at x.
inline __attribute__((always_inline)) floatV group_cost(view_row l, view_row r, int x,
                                                        int k_base, int cols, int min_disp,
                                                        float alpha, floatV edge_lo,
                                                        floatV edge_hi, left_cell a)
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
    EDGE_FIX(cost, x, d_lo, cols, edge_lo, edge_hi)
    return cost;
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
#define HI16(v) __builtin_shufflevector(v, v, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, \
                                        29, 30, 31)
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

inline __attribute__((always_inline)) void group_cost_pair(view_row r, int x, int k_base,
                                                           int cols, int min_disp, float alpha,
                                                           left_cell a, floatV* c0, floatV* c1)
{
    int d_lo = min_disp + k_base;
    int j = cols - 1 - x + d_lo;
    short32w sad = 0;
#pragma unroll
    for (int ch = 0; ch < CN; ++ch)
    {
        short32w diff = (short)a.ch[ch] - __builtin_convertvector(LOAD32(PLANE(r, ch) + j), short32w);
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
    s = (s & (ushort)0x0f0f) + ((s >> 4) & (ushort)0x0f0f);        // bytes <= 24
    s = (s * (ushort)0x0101) >> 8;                                  // the word's sum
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

// The groups of work-item `lid` in a work-group of LWS_K: lid, lid + LWS_K, ... (< NGROUPS).
#define FOR_GROUPS(c, g)                                                                      \
    _Pragma("unroll")                                                                         \
    for (int c = 0, g = lid; c < NCHUNK; ++c, g += LWS_K)                                     \
        if (g < NGROUPS)

// Right-left pass over a stored row of this work-item's groups, `prev` = the cells at cols-1.
inline void pass_right_left(__global store_t* v, __global const float* w, int cols, int lid,
                            floatV* prev)
{
    for (int x = cols - 2; x >= 0; --x)
    {
        float wx = w[x + 1];
        FOR_GROUPS(c, g)
        {
            floatV cur = LOADV(x * NGROUPS + g, v);
            prev[c] = cur + wx * (prev[c] - cur);
            STOREV(prev[c], x * NGROUPS + g, v);
        }
    }
}

// One work-group of LWS_K work-items per row; at every x they cover the row's NUM_DISP_PAD
// consecutive cells (coalesced on GPUs, one contiguous stream per row on CPUs).
// `volume` is only written before it is read, by the same work-item.
__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1)))
void cost_dt_horizontal(__global const ushort* restrict packed_left,
                        __global const ushort* restrict packed_right, int pad, int pstride,
                        __global const float* restrict w_hor, __global store_t* restrict volume,
                        int rows, int cols, int min_disp, float alpha)
{
    int lid = get_local_id(0), y = get_group_id(1);
    view_row l = packed_row(packed_left, rows, y, pad, pstride);
    view_row r = packed_row(packed_right, rows, y, pad, pstride);
    __global const float* w = w_hor + y * cols;
    __global store_t* v = volume + (size_t)y * cols * NUM_DISP_PAD;
    floatV prev[NCHUNK];
#if VEC > 1
    floatV edge_lo[NCHUNK], edge_hi[NCHUNK];
#endif
    FOR_GROUPS(c, g)
    {
#if VEC > 1
        edge_lo[c] = edge_cost(l, r, 0, g * VEC, cols, min_disp, alpha);
        edge_hi[c] = edge_cost(l, r, cols - 1, g * VEC, cols, min_disp, alpha);
        prev[c] = edge_lo[c];  // x = 0
#else
        prev[c] = lane_cost(l, r, 0, g, cols, min_disp, alpha);
#endif
        STOREV(prev[c], g, v);
    }
#if WIDE_PAIRS
    // LWS_K 1: group g is chunk g. Pairs of groups; an odd last group computes a second one
    // past the range (the host pads the right row for it) and drops it. FIX: some group's
    // matches may leave the image at x; the columns in between, [xa, xb), have every match of
    // every group inside and run without the test (about a fifth of the loop's instructions,
    // most of them scalar).
#define WIDE_STEP(x, FIX)                                                                     \
    {                                                                                         \
        float wx = w[x];                                                                      \
        left_cell a = left_at(l, x);                                                          \
        _Pragma("unroll")                                                                     \
        for (int g = 0; g < NGROUPS; g += 2)                                                  \
        {                                                                                     \
            floatV c0, c1;                                                                    \
            group_cost_pair(r, x, g * VEC, cols, min_disp, alpha, a, &c0, &c1);               \
            if (FIX) EDGE_FIX(c0, x, min_disp + g * VEC, cols, edge_lo[g], edge_hi[g])         \
            prev[g] = c0 + wx * (prev[g] - c0);                                               \
            STOREV(prev[g], x * NGROUPS + g, v);                                              \
            if (g + 1 < NGROUPS)                                                              \
            {                                                                                 \
                if (FIX) EDGE_FIX(c1, x, min_disp + (g + 1) * VEC, cols, edge_lo[g + 1],       \
                                  edge_hi[g + 1])                                             \
                prev[g + 1] = c1 + wx * (prev[g + 1] - c1);                                   \
                STOREV(prev[g + 1], x * NGROUPS + g + 1, v);                                  \
            }                                                                                 \
        }                                                                                     \
    }
    // EDGE_FIX is a no-op for every group iff x - (min_disp + NUM_DISP_PAD - 1) >= 0 and
    // x - min_disp <= cols - 1.
    const int xa = clamp(min_disp + NUM_DISP_PAD - 1, 1, cols);
    const int xb = clamp(cols + min_disp, xa, cols);
    for (int x = 1; x < xa; ++x) WIDE_STEP(x, 1)
    for (int x = xa; x < xb; ++x) WIDE_STEP(x, 0)
    for (int x = xb; x < cols; ++x) WIDE_STEP(x, 1)
#undef WIDE_STEP
#else
    for (int x = 1; x < cols; ++x)
    {
        float wx = w[x];
        left_cell a = left_at(l, x);
        FOR_GROUPS(c, g)
        {
#if VEC > 1
            floatV cur = group_cost(l, r, x, g * VEC, cols, min_disp, alpha, edge_lo[c],
                                    edge_hi[c], a);
#else
            floatV cur = group_cost(l, r, x, g, cols, min_disp, alpha, 0.0f, 0.0f, a);
#endif
            prev[c] = cur + wx * (prev[c] - cur);
            STOREV(prev[c], x * NGROUPS + g, v);
        }
    }
#endif
    pass_right_left(v, w, cols, lid, prev);
}

__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1)))
void dt_horizontal_stored(__global store_t* volume, __global const float* w_hor,
                          int rows, int cols)
{
    int lid = get_local_id(0), y = get_group_id(1);
    __global store_t* v = volume + (size_t)y * cols * NUM_DISP_PAD;
    __global const float* w = w_hor + y * cols;
    floatV prev[NCHUNK];
    FOR_GROUPS(c, g) prev[c] = LOADV(g, v);
    for (int x = 1; x < cols; ++x)
    {
        float wx = w[x];
        FOR_GROUPS(c, g)
        {
            floatV cur = LOADV(x * NGROUPS + g, v);
            prev[c] = cur + wx * (prev[c] - cur);
            STOREV(prev[c], x * NGROUPS + g, v);
        }
    }
    pass_right_left(v, w, cols, lid, prev);
}

// Top-bottom pass of the column at `v` (the volume at column x), each row's cells stored by
// STORE(cells, group index, out) at out + y * out_stride (in groups): back into the volume, or
// into local memory (COLUMN_LOCAL). Leaves the cells of the last row in `prev`. A macro: `out`
// may be global or local.
#define TOP_BOTTOM_PASS(out, out_stride, STORE)                                               \
    do                                                                                        \
    {                                                                                         \
        FOR_GROUPS(c, g)                                                                      \
        {                                                                                     \
            prev[c] = LOADV(g, v);                                                            \
            STORE(prev[c], g, out);                                                           \
        }                                                                                     \
        for (int y = 1; y < rows; ++y)                                                        \
        {                                                                                     \
            float wy = w_vert[y * cols + x];                                                  \
            PREFETCH_ROW(v, y + PREFETCH_ROWS, rows, stride);                                 \
            PREFETCH_WEIGHT(w_vert, y + PREFETCH_ROWS, rows, cols, x);                         \
            FOR_GROUPS(c, g)                                                                  \
            {                                                                                 \
                floatV cur = LOADV(y * stride + g, v);                                        \
                prev[c] = cur + wy * (prev[c] - cur);                                         \
                STORE(prev[c], y * (out_stride) + g, out);                                    \
            }                                                                                 \
        }                                                                                     \
    } while (0)

// Both vertical passes of one column on the stored volume (dtIterations > 1).
__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1)))
void dt_vertical_stored(__global store_t* volume, __global const float* w_vert,
                        int rows, int cols)
{
    int lid = get_local_id(0), x = get_group_id(1);
    size_t stride = (size_t)cols * NGROUPS;
    __global store_t* v = volume + (size_t)x * NUM_DISP_PAD;
    floatV prev[NCHUNK];
    TOP_BOTTOM_PASS(v, stride, STOREV);
    for (int y = rows - 2; y >= 0; --y)
    {
        float wy = w_vert[(y + 1) * cols + x];
        FOR_GROUPS(c, g)
        {
            floatV cur = LOADV(y * stride + g, v);
            prev[c] = cur + wy * (prev[c] - cur);
            STOREV(prev[c], y * stride + g, v);
        }
    }
}

__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1)))
void dt_vertical_wta(__global store_t* volume, __global const float* w_vert,
                     __global float* disp, int rows, int cols, int min_disp
#if COLUMN_LOCAL
                     , __local floatV* column
#endif
#if CONFIDENCE
                     , __global float* peak_ratio_out
#endif
                     )
{
    int lid = get_local_id(0), x = get_group_id(1);
    // Disparities whose match lies inside the right image; the same for every row of the column.
    int k0 = max(0, x - (cols - 1) - min_disp), k1 = min(NUM_DISP - 1, x - min_disp);
    if (k0 > k1)
    {   // uniform over the work-group: nothing of this column is ever used
        for (int y = lid; y < rows; y += LWS_K)
        {
            disp[y * cols + x] = (float)(min_disp - 1);
#if CONFIDENCE
            peak_ratio_out[y * cols + x] = 0.0f;
#endif
        }
        return;
    }
    size_t stride = (size_t)cols * NGROUPS;
    __global store_t* v = volume + (size_t)x * NUM_DISP_PAD;
    // Every lane of every group is a disparity whose match is inside the image (most columns).
    const bool interior = NUM_DISP_PAD == NUM_DISP && k0 == 0 && k1 == NUM_DISP - 1;
    floatV prev[NCHUNK];
#if COLUMN_LOCAL
    // Top-bottom into local memory, as floats (no conversions: the pass is bound by its
    // instruction count once the volume's reads are prefetched): each work-item reads back only
    // its own groups, so no barrier; the volume is only read.
#define STORE_COLUMN(cells, i, p) ((p)[i] = (cells))
    TOP_BOTTOM_PASS(column, NGROUPS, STORE_COLUMN);
#define TB_CELLS(y, g) (column[(y) * NGROUPS + (g)])
#else
    TOP_BOTTOM_PASS(v, stride, STOREV);
#define TB_CELLS(y, g) LOADV((y) * stride + (g), v)
#endif
#if LWS_K == 1
    // This work-item holds the whole row of the column, as vectors: one aligned store per group
    // (PoCL splits vstoreN to a float array into pieces).
    floatV rowcv[NGROUPS];
    const float* rowc = (const float*)rowcv;
#define STORE_ROWCV(v, g) (rowcv[g] = (v))
#else
    __local float rowc[NUM_DISP_PAD];
    __local float red_cost[LWS_K];
    __local int red_k[LWS_K];
#define STORE_ROWCV(v, g) STORE_ROWC(v, g, rowc)
#endif
    for (int y = rows - 1; y >= 0; --y)  // bottom-top, fused with the WTA of row y
    {
        float wy = y < rows - 1 ? w_vert[(y + 1) * cols + x] : 0.0f;
        // Lane-wise first minimum over this work-item's groups (k increases with c), then over
        // the lanes, then over the work-group: ties go to the smallest k, as in wta.cl.
        floatV lane_cost = INFINITY;
        intV lane_k = NUM_DISP;
        // One group's cells of row y: the bottom-top step and the lane-wise WTA; MASKED: some
        // lanes' matches leave the image (or are padding) and must not compete.
#define BT_WTA_GROUP(MASKED)                                                                  \
        {                                                                                     \
            if (y < rows - 1)  /* row rows-1 keeps its top-bottom value, as the simple pass */ \
            {                                                                                 \
                floatV cur = TB_CELLS(y, g);                                                  \
                prev[c] = cur + wy * (prev[c] - cur);                                         \
            }                                                                                 \
            STORE_ROWCV(prev[c], g);  /* for the parabola's neighbours */                     \
            intV k = g * VEC + LANE_K;                                                        \
            floatV cost = MASKED ? PICK(prev[c], (floatV)INFINITY, OUTSIDE(k, k0, k1)) : prev[c]; \
            intV better = LESS(cost, lane_cost);                                              \
            lane_cost = PICK(lane_cost, cost, better);                                        \
            lane_k = PICK(lane_k, k, better);                                                 \
        }
        if (interior)  // uniform over the column: a loop without the mask
        {
            FOR_GROUPS(c, g) BT_WTA_GROUP(0)
        }
        else
        {
            FOR_GROUPS(c, g) BT_WTA_GROUP(1)
        }
#undef BT_WTA_GROUP
        float best_cost = INFINITY;
        int best = NUM_DISP;
#if VEC == 1
        best_cost = lane_cost;
        best = lane_k;
#else
        // the smallest cost over the lanes, then the smallest k among the lanes that have it
        best_cost = HMIN(lane_cost);
        best = HMIN(PICK((intV)NUM_DISP, lane_k, lane_cost == best_cost));
#endif
#if LWS_K > 1
        red_cost[lid] = best_cost;
        red_k[lid] = best;
        barrier(CLK_LOCAL_MEM_FENCE);
        for (int s = LWS_K / 2; s > 0; s >>= 1)
        {
            if (lid < s)
            {
                float oc = red_cost[lid + s];
                int ok = red_k[lid + s];
                if (oc < red_cost[lid] || (oc == red_cost[lid] && ok < red_k[lid]))
                {
                    red_cost[lid] = oc;
                    red_k[lid] = ok;
                }
            }
            barrier(CLK_LOCAL_MEM_FENCE);
        }
        best = red_k[0];
        best_cost = red_cost[0];
#endif
#if CONFIDENCE
        // The runner-up: this work-item's groups (their cells of row y are in prev), then the
        // work-group's minimum.
        floatV lane_second = INFINITY;
        FOR_GROUPS(c, g) RUNNER_UP_GROUP(prev[c], g, lane_second, k0, k1, best)
        float second = HMIN_OF(lane_second);
#if LWS_K > 1
        barrier(CLK_LOCAL_MEM_FENCE);  // red_cost[0] has been read by every work-item
        red_cost[lid] = second;
        barrier(CLK_LOCAL_MEM_FENCE);
        for (int s = LWS_K / 2; s > 0; s >>= 1)
        {
            if (lid < s && red_cost[lid + s] < red_cost[lid]) red_cost[lid] = red_cost[lid + s];
            barrier(CLK_LOCAL_MEM_FENCE);
        }
        second = red_cost[0];
#endif
#endif
        if (lid == 0)
        {
#if CONFIDENCE
            peak_ratio_out[y * cols + x] = peak_ratio(best_cost, second);
#endif
            float d = (float)(min_disp + best);
#if SUBPIXEL
            if (best > k0 && best < k1)
            {
                d += parabola_offset(rowc[best - 1], best_cost, rowc[best + 1]);
            }
#endif
            disp[y * cols + x] = d;
        }
#if LWS_K > 1
        barrier(CLK_LOCAL_MEM_FENCE);  // rowc and red_* are rewritten for the next row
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

// The bottom-top step of one row y of a column (STEP: not on row rows - 1, which keeps its
// top-bottom cells) and its WTA over d; `prev`: row y + 1's cells (row rows - 1: its own top-
// bottom cells), `tb`: row y's top-bottom cells. Returns the disparity of row y.
inline __attribute__((always_inline)) float bt_wta_row(floatV* prev, __local const floatV* tb,
                                                       float wy, bool step, bool interior,
                                                       int k0, int k1, int min_disp,
                                                       float* ratio)
{
    floatV rowcv[NGROUPS];  // the row's cells, for the parabola's neighbours
    const float* rowc = (const float*)rowcv;
    floatV lane_cost = INFINITY;
    intV lane_k = NUM_DISP;
#define BT_WTA_CELLS(MASKED, STEP)                                                            \
    _Pragma("unroll")                                                                         \
    for (int g = 0; g < NGROUPS; ++g)                                                         \
    {                                                                                         \
        if (STEP)                                                                             \
        {                                                                                     \
            floatV cur = tb[g];                                                               \
            prev[g] = cur + wy * (prev[g] - cur);                                             \
        }                                                                                     \
        rowcv[g] = prev[g];                                                                   \
        intV k = g * VEC + LANE_K;                                                            \
        floatV cost = MASKED ? PICK(prev[g], (floatV)INFINITY, OUTSIDE(k, k0, k1)) : prev[g]; \
        intV better = LESS(cost, lane_cost);                                                  \
        lane_cost = PICK(lane_cost, cost, better);                                            \
        lane_k = PICK(lane_k, k, better);                                                     \
    }
    if (interior && step) { BT_WTA_CELLS(0, 1) }
    else if (interior) { BT_WTA_CELLS(0, 0) }
    else if (step) { BT_WTA_CELLS(1, 1) }
    else { BT_WTA_CELLS(1, 0) }
#undef BT_WTA_CELLS
#if VEC == 1
    float best_cost = lane_cost;
    int best = lane_k;
#else
    // the smallest cost over the lanes, then the smallest k among the lanes that have it
    float best_cost = HMIN(lane_cost);
    int best = HMIN(PICK((intV)NUM_DISP, lane_k, lane_cost == best_cost));
#endif
    float d = (float)(min_disp + best);
#if SUBPIXEL
    if (best > k0 && best < k1) d += parabola_offset(rowc[best - 1], best_cost, rowc[best + 1]);
#endif
#if CONFIDENCE
    floatV lane_second = INFINITY;
    _Pragma("unroll")
    for (int g = 0; g < NGROUPS; ++g) RUNNER_UP_GROUP(prev[g], g, lane_second, k0, k1, best)
    *ratio = peak_ratio(best_cost, HMIN_OF(lane_second));
#else
    *ratio = 0.0f;
#endif
    return d;
}

// Row y of the top-bottom pass of column xn into `out` (rows x NGROUPS vectors), the running
// cells in `tb`.
inline __attribute__((always_inline)) void tb_row(floatV* tb, __global const store_t* volume,
                                                  __global const float* w_vert, int rows,
                                                  int cols, int xn, int y, __local floatV* out)
{
    size_t stride = (size_t)cols * NGROUPS;
    __global const store_t* v = volume + (size_t)xn * NUM_DISP_PAD;
    if (y == 0)
    {
        _Pragma("unroll")
        for (int g = 0; g < NGROUPS; ++g) out[g] = tb[g] = LOADV(g, v);
        return;
    }
    float wy = w_vert[y * cols + xn];
    PREFETCH_ROW(v, y + PREFETCH_ROWS, rows, stride);
    PREFETCH_WEIGHT(w_vert, y + PREFETCH_ROWS, rows, cols, xn);
    _Pragma("unroll")
    for (int g = 0; g < NGROUPS; ++g)
    {
        floatV cur = LOADV(y * stride + g, v);
        tb[g] = cur + wy * (tb[g] - cur);
        out[y * NGROUPS + g] = tb[g];
    }
}

// One work-item per `cols_per_item` columns (FusedTuning::columnsPerItem); `columns`: two local
// columns of rows x NGROUPS vectors.
__kernel __attribute__((reqd_work_group_size(1, 1, 1)))
void dt_vertical_wta_pipelined(__global const store_t* volume, __global const float* w_vert,
                               __global float* disp, int rows, int cols, int min_disp,
                               int cols_per_item, __local floatV* columns
#if CONFIDENCE
                               , __global float* peak_ratio_out
#endif
                               )
{
    int x0 = get_group_id(1) * cols_per_item, x_end = min(cols, x0 + cols_per_item);
    if (x0 >= cols) return;
    const size_t column = (size_t)rows * NGROUPS;
    floatV tb[NGROUPS], bt[NGROUPS];
    for (int y = 0; y < rows; ++y) tb_row(tb, volume, w_vert, rows, cols, x0, y, columns);
    for (int x = x0; x < x_end; ++x)
    {
        __local const floatV* col = columns + ((x - x0) & 1) * column;
        __local floatV* next = columns + ((x - x0 + 1) & 1) * column;
        const bool has_next = x + 1 < x_end;
        // Disparities whose match lies inside the right image; the same for every row.
        int k0 = max(0, x - (cols - 1) - min_disp), k1 = min(NUM_DISP - 1, x - min_disp);
        const bool interior = NUM_DISP_PAD == NUM_DISP && k0 == 0 && k1 == NUM_DISP - 1;
        _Pragma("unroll")
        for (int g = 0; g < NGROUPS; ++g) bt[g] = col[(rows - 1) * NGROUPS + g];
        for (int i = 0; i < rows; ++i)
        {
            if (has_next) tb_row(tb, volume, w_vert, rows, cols, x + 1, i, next);
            int y = rows - 1 - i;
            float ratio = 0.0f;
            if (k0 > k1)  // nothing of this column is ever used
                disp[y * cols + x] = (float)(min_disp - 1);
            else
                disp[y * cols + x] =
                    bt_wta_row(bt, col + y * NGROUPS, i > 0 ? w_vert[(y + 1) * cols + x] : 0.0f,
                               i > 0, interior, k0, k1, min_disp, &ratio);
#if CONFIDENCE
            peak_ratio_out[y * cols + x] = ratio;
#endif
        }
    }
}
#endif
