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
//   CN, CENSUS_R   as in cost_volume.cl                               default 3, 3
//   NUM_DISP       number of disparities D                            default 64
//   VEC            disparities per work-item vector (1, 2, 4, 8, 16)  default 4
//   LWS_K          work-items per row / column (power of 2)           default 16
//   SUBPIXEL       as in wta.cl                                       default 1
//   HALF_STORAGE   1: the stored volume is half precision (vload_half/vstore_half), 0: float
#pragma OPENCL FP_CONTRACT OFF

#ifndef CN
#define CN 3
#endif
#ifndef CENSUS_R
#define CENSUS_R 3
#endif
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

#define CENSUS_BITS ((2 * CENSUS_R + 1) * (2 * CENSUS_R + 1) - 1)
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
#define LOADV(i, p) CAT(vload_half, VEC)(i, p)
#define STOREV(v, i, p) CAT(vstore_half, VEC)(v, i, p)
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
#define PICK(a, b, c) select(a, b, c)
// Minimum over the lanes by halving (float or int vectors).
#define HMIN2(v) min((v).s0, (v).s1)
#define HMIN4(v) HMIN2(min((v).lo, (v).hi))
#define HMIN8(v) HMIN4(min((v).lo, (v).hi))
#define HMIN16(v) HMIN8(min((v).lo, (v).hi))
#define HMIN CAT(HMIN, VEC)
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

// The pixel as one uint (B | G << 8 | R << 16, or the gray value), so that the cost of VEC
// disparities reads VEC consecutive uints of the right image instead of 3*VEC gathered bytes.
__kernel void pack_color(__global const uchar* src, int src_step, int src_offset,
                         __global uint* packed, int rows, int cols)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    __global const uchar* p = src + src_offset + y * src_step + x * CN;
    uint v = 0;
    for (int ch = 0; ch < CN; ++ch) v |= (uint)p[ch] << (8 * ch);
    packed[y * cols + x] = v;
}

inline float cost_of(uint a, uint b, ulong ca, ulong cb, float alpha)
{
    int sad = 0;
    for (int ch = 0; ch < CN; ++ch)
        sad += abs((int)((a >> (8 * ch)) & 255u) - (int)((b >> (8 * ch)) & 255u));
    int ham = popcount(ca ^ cb);
    return alpha * ((float)sad * (1.0f / (255.0f * CN)))
         + (1.0f - alpha) * ((float)ham * (1.0f / CENSUS_BITS));
}

// The cost of cost_volume.cl (the same operations) for the VEC disparities of the group that
// starts at k_base, at column x. Inside the image every lane matches left x, and the lanes'
// matches are VEC consecutive right pixels in reverse order: vector loads and arithmetic.
// Elsewhere lane by lane: padded lanes take the last disparity, and slices with no match at all
// (|d| >= cols, never valid in the WTA) read clamped pixels so that no access leaves the rows.
inline floatV group_cost(__global const uint* pl, __global const uint* pr,
                         __global const ulong* cl, __global const ulong* cr,
                         int x, int k_base, int cols, int min_disp, float alpha)
{
#if VEC > 1
    int d_lo = min_disp + k_base, d_hi = d_lo + VEC - 1;
    if (k_base + VEC <= NUM_DISP && x - d_hi >= 0 && x - d_lo <= cols - 1)
    {
        int xr = x - d_hi;  // the match of the last lane; lane j matches xr + VEC - 1 - j
        CAT(uint, VEC) b = shuffle(CAT(vload, VEC)(0, pr + xr), (CAT(uint, VEC))(REV_IDX));
        CAT(ulong, VEC) cb = shuffle(CAT(vload, VEC)(0, cr + xr), (CAT(ulong, VEC))(REV_IDX));
        uint a = pl[x];
        CAT(uint, VEC) sad = 0;
        for (int ch = 0; ch < CN; ++ch)
            sad += abs_diff((a >> (8 * ch)) & 255u, (b >> (8 * ch)) & 255u);
        CAT(ulong, VEC) ham = popcount(cl[x] ^ cb);
        return alpha * (CAT(convert_float, VEC)(sad) * (1.0f / (255.0f * CN)))
             + (1.0f - alpha) * (CAT(convert_float, VEC)(ham) * (1.0f / CENSUS_BITS));
    }
#endif
    float c[VEC];
    for (int j = 0; j < VEC; ++j)
    {
        int d = min_disp + min(k_base + j, NUM_DISP - 1);
        int xl = min(max(x, max(d, 0)), min(cols - 1, cols - 1 + d));
        xl = clamp(xl, 0, cols - 1);
        int xr = clamp(xl - d, 0, cols - 1);
        c[j] = cost_of(pl[xl], pr[xr], cl[xl], cr[xr], alpha);
    }
    return LOAD_PRIV(c);
}

// The groups of work-item `lid` in a work-group of LWS_K: lid, lid + LWS_K, ... (< NGROUPS).
#define FOR_GROUPS(c, g)                                                                      \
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
void cost_dt_horizontal(__global const uint* packed_left, __global const uint* packed_right,
                        __global const ulong* census_left, __global const ulong* census_right,
                        __global const float* w_hor, __global store_t* volume,
                        int rows, int cols, int min_disp, float alpha)
{
    int lid = get_local_id(0), y = get_group_id(1);
    __global const uint* pl = packed_left + y * cols;
    __global const uint* pr = packed_right + y * cols;
    __global const ulong* cl = census_left + y * cols;
    __global const ulong* cr = census_right + y * cols;
    __global const float* w = w_hor + y * cols;
    __global store_t* v = volume + (size_t)y * cols * NUM_DISP_PAD;
    floatV prev[NCHUNK];
    FOR_GROUPS(c, g)
    {
        prev[c] = group_cost(pl, pr, cl, cr, 0, g * VEC, cols, min_disp, alpha);
        STOREV(prev[c], g, v);
    }
    for (int x = 1; x < cols; ++x)
    {
        float wx = w[x];
        FOR_GROUPS(c, g)
        {
            floatV cur = group_cost(pl, pr, cl, cr, x, g * VEC, cols, min_disp, alpha);
            prev[c] = cur + wx * (prev[c] - cur);
            STOREV(prev[c], x * NGROUPS + g, v);
        }
    }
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

// Top-bottom pass of one column, stored; leaves the cells of the last row in `prev`.
inline void pass_top_bottom(__global store_t* v, __global const float* w_vert, int rows,
                            int cols, int x, int lid, floatV* prev)
{
    size_t stride = (size_t)cols * NGROUPS;  // one row, in groups
    FOR_GROUPS(c, g) prev[c] = LOADV(g, v);
    for (int y = 1; y < rows; ++y)
    {
        float wy = w_vert[y * cols + x];
        FOR_GROUPS(c, g)
        {
            floatV cur = LOADV(y * stride + g, v);
            prev[c] = cur + wy * (prev[c] - cur);
            STOREV(prev[c], y * stride + g, v);
        }
    }
}

// Both vertical passes of one column on the stored volume (dtIterations > 1).
__kernel __attribute__((reqd_work_group_size(LWS_K, 1, 1)))
void dt_vertical_stored(__global store_t* volume, __global const float* w_vert,
                        int rows, int cols)
{
    int lid = get_local_id(0), x = get_group_id(1);
    size_t stride = (size_t)cols * NGROUPS;
    __global store_t* v = volume + (size_t)x * NUM_DISP_PAD;
    floatV prev[NCHUNK];
    pass_top_bottom(v, w_vert, rows, cols, x, lid, prev);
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
                     __global float* disp, int rows, int cols, int min_disp)
{
    int lid = get_local_id(0), x = get_group_id(1);
    // Disparities whose match lies inside the right image; the same for every row of the column.
    int k0 = max(0, x - (cols - 1) - min_disp), k1 = min(NUM_DISP - 1, x - min_disp);
    if (k0 > k1)
    {   // uniform over the work-group: nothing of this column is ever used
        for (int y = lid; y < rows; y += LWS_K) disp[y * cols + x] = (float)(min_disp - 1);
        return;
    }
    size_t stride = (size_t)cols * NGROUPS;
    __global store_t* v = volume + (size_t)x * NUM_DISP_PAD;
    floatV prev[NCHUNK];
    pass_top_bottom(v, w_vert, rows, cols, x, lid, prev);
#if LWS_K == 1
    float rowc[NUM_DISP_PAD];       // this work-item holds the whole column
#else
    __local float rowc[NUM_DISP_PAD];
    __local float red_cost[LWS_K];
    __local int red_k[LWS_K];
#endif
    for (int y = rows - 1; y >= 0; --y)  // bottom-top, fused with the WTA of row y
    {
        float wy = y < rows - 1 ? w_vert[(y + 1) * cols + x] : 0.0f;
        // Lane-wise first minimum over this work-item's groups (k increases with c), then over
        // the lanes, then over the work-group: ties go to the smallest k, as in wta.cl.
        floatV lane_cost = INFINITY;
        intV lane_k = NUM_DISP;
        FOR_GROUPS(c, g)
        {
            if (y < rows - 1)  // row rows-1 keeps its top-bottom value, as in the simple pass
            {
                floatV cur = LOADV(y * stride + g, v);
                prev[c] = cur + wy * (prev[c] - cur);
            }
            STORE_ROWC(prev[c], g, rowc);  // for the parabola's neighbours
            intV k = g * VEC + LANE_K;
            floatV cost = PICK(prev[c], (floatV)INFINITY, OUTSIDE(k, k0, k1));
            intV better = LESS(cost, lane_cost);
            lane_cost = PICK(lane_cost, cost, better);
            lane_k = PICK(lane_k, k, better);
        }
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
        if (lid == 0)
        {
            float d = (float)(min_disp + best);
#if SUBPIXEL
            if (best > k0 && best < k1)
            {
                float cm = rowc[best - 1], cp = rowc[best + 1];
                float denom = cm + cp - 2.0f * best_cost;
                if (denom > 0.0f) d += (cm - cp) / (2.0f * denom);
            }
#endif
            disp[y * cols + x] = d;
        }
#if LWS_K > 1
        barrier(CLK_LOCAL_MEM_FENCE);  // rowc and red_* are rewritten for the next row
#endif
    }
}
