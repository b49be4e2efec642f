// SPDX-License-Identifier: Apache-2.0
// The layers of the HED-style edge CNN (src/stages/edge_cnn.hpp, docs/weights-format.md).
//
// Every kernel checks every global id against its range (OpenCV rounds global sizes up).
// Feature maps are CV_32F CHW: plane c of a map with H rows is rows [c*H, (c+1)*H); every map
// is passed as (pointer, step in bytes, offset in bytes) so that views into larger maps work.
// A batch of N images is NCHW: plane c of image n is rows [(n*C + c)*H, (n*C + c + 1)*H) of
// the inputs; the kernels that take `batch` enumerate (image, group of channels) in dimension
// 2 and the ones that also take `dst_image_rows` write image n from row n * dst_image_rows of
// their output (a view into a larger map, e.g. the side maps' concatenation). Every output
// value is computed with the same float operations whatever the batch.
// Bilinear resampling is PyTorch's align_corners=False: src = (dst + 0.5) * in/out - 0.5,
// clamped to [0, in-1]; the C++ reference computes it with the same float operations.
//
// Options (-D): TW, TH  tile of the tiled 3x3 convolution (work-group TW x TH), default 16 x 8;
//               KO      output channels per work-item of the convolutions, default 16;
//               KI      input planes staged per barrier by the tiled 3x3 convolution, default 1;
//               PX      pixels per work-item of cnn_conv3x3_relu_vec (2, 3, 4, 8 or 16), default 8;
//               PX1     pixels per work-item of cnn_conv1x1 (1, 2, 4, 8 or 16), default 1;
//               PXR     pixels per work-item of cnn_input, cnn_resize, cnn_maxpool2 (1, 2, 4,
//                       8 or 16), default 1.
// The host picks them per device in one place (conv3x3Plan, src/stages/edge_cnn_layers.cpp).
#pragma OPENCL FP_CONTRACT OFF

#ifndef TW
#define TW 16
#endif
#ifndef TH
#define TH 8
#endif
#ifndef KO
#define KO 16
#endif
#ifndef KI
#define KI 1
#endif

#define VCAT_(a, b) a##b
#define VCAT(a, b)  VCAT_(a, b)

// Stores vector v of N floats (VSTORE: its vstoreN, or a scalar store for N = 1) at row[x0 ..]:
// in one go where the whole vector fits, else only its lanes before `cols`, through a copy.
#define VSTORE_SCALAR(v, i, p) ((p)[i] = (v))
#define STORE_ROW_PREFIX(v, N, VSTORE, row, x0, cols)                                              \
    do {                                                                                           \
        if ((x0) + (N) <= (cols))                                                                  \
            VSTORE(v, 0, (row) + (x0));                                                            \
        else                                                                                       \
        {                                                                                          \
            float t_[N];                                                                           \
            VSTORE(v, 0, t_);                                                                      \
            for (int i_ = 0; i_ < (cols) - (x0); ++i_) (row)[(x0) + i_] = t_[i_];                  \
        }                                                                                          \
    } while (0)

// Pixels per work-item of the input layer, the resize and the max-pool (-D PXR: 1, 2, 4, 8 or
// 16; default 1): one vector of consecutive output pixels of a row (PoCL vectorizes explicit
// vectors only), the same float operations per pixel as PXR 1.
#ifndef PXR
#define PXR 1
#endif
#if PXR > 1
#define floatR         VCAT(float, PXR)
#define intR           VCAT(int, PXR)
#define convert_floatR VCAT(convert_float, PXR)
#define convert_intR   VCAT(convert_int, PXR)
#define vloadR         VCAT(vload, PXR)
#define vstoreR        VCAT(vstore, PXR)
#if PXR == 2
#define LANES_R ((int2)(0, 1))
#elif PXR == 4
#define LANES_R ((int4)(0, 1, 2, 3))
#elif PXR == 8
#define LANES_R ((int8)(0, 1, 2, 3, 4, 5, 6, 7))
#else
#define LANES_R ((int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#endif
#endif

#define ROW(base, step, offset, r)  ((__global float*)((base) + (offset) + (r) * (step)))
#define CROW(base, step, offset, r) ((__global const float*)((base) + (offset) + (r) * (step)))

// One source coordinate of the bilinear resampling: x0, x1 and the weight of x1.
inline void bilinear_coord(int dst, int in, int out, int* x0, int* x1, float* l)
{
    float scale = (float)in / (float)out;
    float s = ((float)dst + 0.5f) * scale - 0.5f;
    s = clamp(s, 0.0f, (float)(in - 1));
    int i = (int)s;
    *x0 = i;
    *x1 = min(i + 1, in - 1);
    *l = s - (float)i;
}

inline float lerp2(float a, float b, float c, float d, float lx, float ly)
{
    float top = (1.0f - lx) * a + lx * b;
    float bot = (1.0f - lx) * c + lx * d;
    return (1.0f - ly) * top + ly * bot;
}

#if PXR > 1
// bilinear_coord for the PXR outputs dst .. dst + PXR - 1, lane by lane the same operations.
inline void bilinear_coords(int dst, int in, int out, intR* x0, intR* x1, floatR* l)
{
    float scale = (float)in / (float)out;
    floatR s = (convert_floatR(dst + LANES_R) + 0.5f) * scale - 0.5f;
    s = select(s, (floatR)(0.0f), s < 0.0f);
    s = select(s, (floatR)((float)(in - 1)), s > (float)(in - 1));
    intR i = convert_intR(s);
    *x0 = i;
    *x1 = select(i + 1, (intR)(in - 1), i + 1 > in - 1);
    *l = s - convert_floatR(i);
}

inline floatR lerp2R(floatR a, floatR b, floatR c, floatR d, floatR lx, float ly)
{
    floatR top = (1.0f - lx) * a + lx * b;
    floatR bot = (1.0f - lx) * c + lx * d;
    return (1.0f - ly) * top + ly * bot;
}

#endif

// 8-bit image (cn channels) -> 3 planes at out_rows x out_cols; model channel c reads image
// channel map_c, x = (p - mean_c) * scale per pixel, then bilinear downsampling.
__kernel void cnn_input(__global const uchar* img, int img_step, int img_offset, int in_rows,
                        int in_cols, int cn, __global uchar* dst, int dst_step, int dst_offset,
                        int out_rows, int out_cols, int map0, int map1, int map2, float mean0,
                        float mean1, float mean2, float scale)
{
    int x = get_global_id(0) * PXR, y = get_global_id(1);
    if (x >= out_cols || y >= out_rows) return;
    int y0, y1;
    float ly;
    bilinear_coord(y, in_rows, out_rows, &y0, &y1, &ly);
    __global const uchar* r0 = img + img_offset + y0 * img_step;
    __global const uchar* r1 = img + img_offset + y1 * img_step;
    int maps[3] = { map0, map1, map2 };
    float means[3] = { mean0, mean1, mean2 };
#if PXR == 1
    int x0, x1;
    float lx;
    bilinear_coord(x, in_cols, out_cols, &x0, &x1, &lx);
    for (int c = 0; c < 3; ++c)
    {
        int m = maps[c];
        float a = ((float)r0[x0 * cn + m] - means[c]) * scale;
        float b = ((float)r0[x1 * cn + m] - means[c]) * scale;
        float e = ((float)r1[x0 * cn + m] - means[c]) * scale;
        float d = ((float)r1[x1 * cn + m] - means[c]) * scale;
        ROW(dst, dst_step, dst_offset, c * out_rows + y)[x] = lerp2(a, b, e, d, lx, ly);
    }
#else
    intR x0v, x1v;
    floatR lx;
    bilinear_coords(x, in_cols, out_cols, &x0v, &x1v, &lx);
    int i0[PXR], i1[PXR];
    vstoreR(x0v * cn, 0, i0);
    vstoreR(x1v * cn, 0, i1);
    for (int c = 0; c < 3; ++c)
    {
        int m = maps[c];
        float a[PXR], b[PXR], e[PXR], d[PXR];
        for (int i = 0; i < PXR; ++i)
        {
            a[i] = (float)r0[i0[i] + m];
            b[i] = (float)r0[i1[i] + m];
            e[i] = (float)r1[i0[i] + m];
            d[i] = (float)r1[i1[i] + m];
        }
        floatR va = (vloadR(0, a) - means[c]) * scale, vb = (vloadR(0, b) - means[c]) * scale;
        floatR ve = (vloadR(0, e) - means[c]) * scale, vd = (vloadR(0, d) - means[c]) * scale;
        __global float* out = ROW(dst, dst_step, dst_offset, c * out_rows + y);
        STORE_ROW_PREFIX(lerp2R(va, vb, ve, vd, lx, ly), PXR, vstoreR, out, x, out_cols);
    }
#endif
}

// The 3x3 convolutions are contracted: each weight term is one fused multiply-add (on AVX-512
// with the weight broadcast from memory: vfmadd231ps) instead of a multiply and an add. They
// differ from the separately rounded C++ reference by float rounding only
// (tests/test_edge_cnn.cpp: 1e-5 relative); the fused form is faster (docs/cnn.md).
#pragma OPENCL FP_CONTRACT ON

// 3x3 convolution (zero padding 1) + bias + ReLU. Work-group TW x TH pixels; each work-item
// computes KO output channels (dimension 2 enumerates the groups of KO). KI input planes at a
// time are staged through local memory with their one-pixel halo.
__kernel __attribute__((reqd_work_group_size(TW, TH, 1))) void
cnn_conv3x3_relu(__global const uchar* src, int src_step, int src_offset, __global uchar* dst,
                 int dst_step, int dst_offset, __global const float* weight,
                 __global const float* bias, int cin, int cout, int rows, int cols, int batch)
{
    __local float tile[KI][TH + 2][TW + 2];
    const int lx = get_local_id(0), ly = get_local_id(1);
    const int gx0 = get_group_id(0) * TW, gy0 = get_group_id(1) * TH;
    const int x = gx0 + lx, y = gy0 + ly;
    // Dimension 2: image n, group of KO output channels (launched exactly: co0 < cout).
    const int groups = (cout + KO - 1) / KO, n = get_group_id(2) / groups;
    const int co0 = (get_group_id(2) - n * groups) * KO;
    if (n >= batch) return;  // the whole work-group: no barrier is left waiting
    src_offset += n * cin * rows * src_step;
    dst_offset += n * cout * rows * dst_step;
    float acc[KO];
#pragma unroll
    for (int k = 0; k < KO; ++k) acc[k] = 0.0f;
    for (int ci0 = 0; ci0 < cin; ci0 += KI)
    {
        for (int i = ly * TW + lx; i < KI * (TH + 2) * (TW + 2); i += TW * TH)
        {
            int q = i / ((TH + 2) * (TW + 2)), r = i - q * ((TH + 2) * (TW + 2));
            int ty = r / (TW + 2), tx = r - ty * (TW + 2);
            int sy = gy0 + ty - 1, sx = gx0 + tx - 1, ci = ci0 + q;
            float v = 0.0f;
            if (ci < cin && sy >= 0 && sy < rows && sx >= 0 && sx < cols)
                v = CROW(src, src_step, src_offset, ci * rows + sy)[sx];
            tile[q][ty][tx] = v;
        }
        barrier(CLK_LOCAL_MEM_FENCE);
        const int nq = min(KI, cin - ci0);
        for (int q = 0; q < nq; ++q)
        {
            float t[9];
            for (int dy = 0; dy < 3; ++dy)
                for (int dx = 0; dx < 3; ++dx) t[dy * 3 + dx] = tile[q][ly + dy][lx + dx];
#pragma unroll
            for (int k = 0; k < KO; ++k)
            {
                int co = min(co0 + k, cout - 1);
                __global const float* w = weight + (co * cin + ci0 + q) * 9;
                float s = acc[k];
                for (int j = 0; j < 9; ++j) s += w[j] * t[j];
                acc[k] = s;
            }
        }
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    if (x >= cols || y >= rows) return;
#pragma unroll
    for (int k = 0; k < KO; ++k)
    {
        int co = co0 + k;
        if (co < cout)
            ROW(dst, dst_step, dst_offset, co * rows + y)[x] = fmax(acc[k] + bias[co], 0.0f);
    }
}

// 3x3 convolution (zero padding 1) + bias + ReLU for CPU devices: no local memory and no
// barriers (on a CPU both are copies and loop splits, the caches do the reuse); each work-item
// computes PX consecutive pixels of one row as one floatPX vector, for KO output channels
// (dimension 2 enumerates the groups of KO), so that the compiler keeps KO vector accumulators
// in registers and every weight is one broadcast. Same summation order as cnn_conv3x3_relu.
#ifndef PX
#define PX 8
#endif
#define floatPX  VCAT(float, PX)
#define vloadPX  VCAT(vload, PX)
#define vstorePX VCAT(vstore, PX)

__kernel void cnn_conv3x3_relu_vec(__global const uchar* src, int src_step, int src_offset,
                                   __global uchar* dst, int dst_step, int dst_offset,
                                   __global const float* weight, __global const float* bias,
                                   int cin, int cout, int rows, int cols, int batch)
{
    // Dimension 2: image n, group of KO output channels.
    const int groups = (cout + KO - 1) / KO, n = get_global_id(2) / groups;
    const int x0 = get_global_id(0) * PX, y = get_global_id(1);
    const int co0 = (get_global_id(2) - n * groups) * KO;
    if (x0 >= cols || y >= rows || n >= batch) return;
    src_offset += n * cin * rows * src_step;
    dst_offset += n * cout * rows * dst_step;
    // Inside: the PX + 2 inputs x0-1 .. x0+PX are all in the row (no zero padding to apply).
    const bool inside = x0 >= 1 && x0 + PX + 1 <= cols;
    // KO accumulators in registers: the loops over k are unrolled (KO is a constant).
    floatPX acc[KO];
#pragma unroll
    for (int k = 0; k < KO; ++k) acc[k] = (floatPX)(0.0f);
    for (int ci = 0; ci < cin; ++ci)
        for (int dy = 0; dy < 3; ++dy)
        {
            const int sy = y + dy - 1;
            if (sy < 0 || sy >= rows) continue;  // zero padding: no contribution
            __global const float* r = CROW(src, src_step, src_offset, ci * rows + sy);
            floatPX a, b, c;  // the row at x0 - 1, x0, x0 + 1
            if (inside)
            {
                a = vloadPX(0, r + x0 - 1);
                b = vloadPX(0, r + x0);
                c = vloadPX(0, r + x0 + 1);
            }
            else
            {
                float v[PX + 2];
                for (int i = 0; i < PX + 2; ++i)
                {
                    const int sx = x0 - 1 + i;
                    v[i] = sx >= 0 && sx < cols ? r[sx] : 0.0f;
                }
                a = vloadPX(0, v);
                b = vloadPX(0, v + 1);
                c = vloadPX(0, v + 2);
            }
#pragma unroll
            for (int k = 0; k < KO; ++k)
            {
                const int co = min(co0 + k, cout - 1);
                __global const float* w = weight + (co * cin + ci) * 9 + dy * 3;
                floatPX s = acc[k];
                s += w[0] * a;
                s += w[1] * b;
                s += w[2] * c;
                acc[k] = s;
            }
        }
#pragma unroll
    for (int k = 0; k < KO; ++k)
    {
        const int co = co0 + k;
        if (co >= cout) break;
        const floatPX o = fmax(acc[k] + bias[co], (floatPX)(0.0f));
        __global float* d = ROW(dst, dst_step, dst_offset, co * rows + y);
        STORE_ROW_PREFIX(o, PX, vstorePX, d, x0, cols);
    }
}

#pragma OPENCL FP_CONTRACT OFF

// 2x2 max-pool, stride 2, floor (out = in/2). Dimension 2: the channel (a batch: N*C planes).
__kernel void cnn_maxpool2(__global const uchar* src, int src_step, int src_offset, int in_rows,
                           __global uchar* dst, int dst_step, int dst_offset, int out_rows,
                           int out_cols, int channels)
{
    int x = get_global_id(0) * PXR, y = get_global_id(1), c = get_global_id(2);
    if (x >= out_cols || y >= out_rows || c >= channels) return;
    __global const float* r0 = CROW(src, src_step, src_offset, c * in_rows + 2 * y);
    __global const float* r1 = CROW(src, src_step, src_offset, c * in_rows + 2 * y + 1);
    __global float* out = ROW(dst, dst_step, dst_offset, c * out_rows + y);
#if PXR > 1
    if (x + PXR <= out_cols)  // inputs 2x .. 2x + 2 PXR - 1: two vectors per row
    {
        floatR a0 = vloadR(0, r0 + 2 * x), a1 = vloadR(0, r0 + 2 * x + PXR);
        floatR b0 = vloadR(0, r1 + 2 * x), b1 = vloadR(0, r1 + 2 * x + PXR);
        floatR ev0 = (floatR)(a0.even, a1.even), od0 = (floatR)(a0.odd, a1.odd);
        floatR ev1 = (floatR)(b0.even, b1.even), od1 = (floatR)(b0.odd, b1.odd);
        vstoreR(fmax(fmax(ev0, od0), fmax(ev1, od1)), 0, out + x);
        return;
    }
    for (int i = x; i < out_cols; ++i)
        out[i] = fmax(fmax(r0[2 * i], r0[2 * i + 1]), fmax(r1[2 * i], r1[2 * i + 1]));
#else
    out[x] = fmax(fmax(r0[2 * x], r0[2 * x + 1]), fmax(r1[2 * x], r1[2 * x + 1]));
#endif
}

// Pixels per work-item of cnn_conv1x1 (-D PX1: 1, 2, 4, 8 or 16; default 1): as one vector, as
// the 3x3 convolution's PX, because PoCL vectorizes explicit vectors only.
#ifndef PX1
#define PX1 1
#endif
#if PX1 == 1
#define float1x1            float
#define int1x1              int
#define LOAD1X1(p)          (*(p))
#define VSTORE1X1           VSTORE_SCALAR
#define CONVERT_INT1X1(v)   ((int)(v))
#define CONVERT_FLOAT1X1(v) ((float)(v))
#define AS_FLOAT1X1(v)      as_float(v)
#define TRUE1X1             1  // a true scalar comparison
#else
#define float1x1            VCAT(float, PX1)
#define int1x1              VCAT(int, PX1)
#define LOAD1X1(p)          VCAT(vload, PX1)(0, p)
#define VSTORE1X1           VCAT(vstore, PX1)
#define CONVERT_INT1X1(v)   VCAT(convert_int, PX1)(v)
#define CONVERT_FLOAT1X1(v) VCAT(convert_float, PX1)(v)
#define AS_FLOAT1X1(v)      VCAT(as_float, PX1)(v)
#define TRUE1X1             (-1)  // a true lane of a vector comparison
#endif

// exp(x) from plain arithmetic (Cephes' expf: x = n ln2 + r, |r| <= ln2/2, a degree-6
// polynomial in r, times 2^n built from its bits), within 2 ulp of exp for x in [-87, 88] and
// clamped outside: PoCL's exp() is a scalar library call per lane, which dominated the fuse
// layer (docs/cnn.md).
#define DEFINE_EXP_ARITH(NAME, T, IT, CVT_INT, CVT_FLOAT, AS_FLOAT, TRUE_)                         \
    inline T NAME(T x)                                                                             \
    {                                                                                              \
        x = x < -87.0f ? (T)(-87.0f) : (x > 88.0f ? (T)(88.0f) : x);                               \
        T t = x * 1.44269504088896341f + 0.5f;                                                     \
        IT n = CVT_INT(t);                 /* truncated */                                         \
        n -= (CVT_FLOAT(n) > t) * (TRUE_); /* floor */                                             \
        T fn = CVT_FLOAT(n);                                                                       \
        T r = x - fn * 0.693359375f - fn * -2.12194440e-4f;                                        \
        T p = 1.9875691500e-4f;                                                                    \
        p = p * r + 1.3981999507e-3f;                                                              \
        p = p * r + 8.3334519073e-3f;                                                              \
        p = p * r + 4.1665795894e-2f;                                                              \
        p = p * r + 1.6666665459e-1f;                                                              \
        p = p * r + 5.0000001201e-1f;                                                              \
        p = p * r * r + r + 1.0f;                                                                  \
        return p * AS_FLOAT((n + 127) << 23);                                                      \
    }
#define CVT_INT1(v)   ((int)(v))
#define CVT_FLOAT1(v) ((float)(v))
DEFINE_EXP_ARITH(exp_arith1, float, int, CVT_INT1, CVT_FLOAT1, as_float, 1)
#if PX1 == 1
#define exp_arith exp_arith1
#else
DEFINE_EXP_ARITH(exp_arith, float1x1, int1x1, CONVERT_INT1X1, CONVERT_FLOAT1X1, AS_FLOAT1X1,
                 TRUE1X1)
#endif

// 1x1 convolution + bias, PX1 consecutive pixels of a row and KO output channels per
// work-item (dimension 2: image, group of KO). act 1: the fuse layer's
// W = exp(-sigma * sigmoid(z)); act 2: a prior model's fuse layer, s = sigma * sigmoid(z).
__kernel void cnn_conv1x1(__global const uchar* src, int src_step, int src_offset,
                          __global uchar* dst, int dst_step, int dst_offset,
                          __global const float* weight, __global const float* bias, int cin,
                          int cout, int rows, int cols, int act, float sigma, int batch,
                          int dst_image_rows)
{
    const int groups = (cout + KO - 1) / KO, n = get_global_id(2) / groups;
    int x = get_global_id(0) * PX1, y = get_global_id(1);
    int co0 = (get_global_id(2) - n * groups) * KO;
    if (x >= cols || y >= rows || n >= batch) return;
    src_offset += n * cin * rows * src_step;
    dst_offset += n * dst_image_rows * dst_step;
    const bool whole = x + PX1 <= cols;  // else the row's last pixels, through a private copy
    float1x1 acc[KO];
#pragma unroll
    for (int k = 0; k < KO; ++k) acc[k] = 0.0f;
    for (int ci = 0; ci < cin; ++ci)
    {
        __global const float* r = CROW(src, src_step, src_offset, ci * rows + y) + x;
        float1x1 v;
        if (whole)
            v = LOAD1X1(r);
        else
        {
            float t[PX1];
            for (int i = 0; i < PX1; ++i) t[i] = i < cols - x ? r[i] : 0.0f;
            v = LOAD1X1(t);
        }
#pragma unroll
        for (int k = 0; k < KO; ++k)
        {
            int co = min(co0 + k, cout - 1);
            acc[k] += weight[co * cin + ci] * v;
        }
    }
#pragma unroll
    for (int k = 0; k < KO; ++k)
    {
        int co = co0 + k;
        if (co >= cout) break;
        float1x1 z = acc[k] + bias[co];
        if (act == 1)
        {
            float1x1 e = 1.0f / (1.0f + exp_arith(-z));
            z = exp_arith(-sigma * e);
            z = select(z, (float1x1)(0.0f), isnan(z));  // weights gone NaN: no link (W = 0)
        }
        else if (act == 2)  // a prior model's exponent: sigma * sigmoid(z)
            z = sigma * (1.0f / (1.0f + exp_arith(-z)));
        __global float* d = ROW(dst, dst_step, dst_offset, co * rows + y);
        STORE_ROW_PREFIX(z, PX1, VSTORE1X1, d, x, cols);
    }
}

// A prior model's weights (docs/weights-format.md), in place: the full-resolution exponents s
// become W = exp(-s * (a + b * sum_c |I_c(p) - I_c(q)|)), the classical weights of
// cl/edge_weights.cl raised to the power s; 0 where the neighbour q is missing (x = 0 for W_hor,
// y = 0 for W_vert). Dimension 2: the map (0: W_hor, 1: W_vert).
__kernel void cnn_prior_weights(__global const uchar* img, int img_step, int img_offset, int cn,
                                __global uchar* w_hor, int hor_step, int hor_offset,
                                __global uchar* w_vert, int vert_step, int vert_offset, int rows,
                                int cols, float a, float b)
{
    int x = get_global_id(0), y = get_global_id(1), m = get_global_id(2);
    if (x >= cols || y >= rows || m >= 2) return;
    __global float* w =
        m == 0 ? ROW(w_hor, hor_step, hor_offset, y) : ROW(w_vert, vert_step, vert_offset, y);
    if ((m == 0 && x == 0) || (m == 1 && y == 0))
    {
        w[x] = 0.0f;
        return;
    }
    __global const uchar* p = img + img_offset + y * img_step + x * cn;
    __global const uchar* q = m == 0 ? p - cn : p - img_step;
    int sum = 0;
    for (int c = 0; c < cn; ++c) sum += abs((int)p[c] - (int)q[c]);
    const float v = exp_arith1(-w[x] * (a + b * (float)sum));
    w[x] = isnan(v) ? 0.0f : v;  // exponents gone NaN: no link (W = 0), as cnn_conv1x1
}

// Bilinear resize of every plane (dimension 2: image, channel) from in_rows x in_cols.
__kernel void cnn_resize(__global const uchar* src, int src_step, int src_offset, int in_rows,
                         int in_cols, __global uchar* dst, int dst_step, int dst_offset,
                         int out_rows, int out_cols, int channels, int batch, int dst_image_rows)
{
    const int n = get_global_id(2) / channels;
    int x = get_global_id(0) * PXR, y = get_global_id(1), c = get_global_id(2) - n * channels;
    if (x >= out_cols || y >= out_rows || n >= batch) return;
    src_offset += n * channels * in_rows * src_step;
    dst_offset += n * dst_image_rows * dst_step;
    int y0, y1;
    float ly;
    bilinear_coord(y, in_rows, out_rows, &y0, &y1, &ly);
    __global const float* r0 = CROW(src, src_step, src_offset, c * in_rows + y0);
    __global const float* r1 = CROW(src, src_step, src_offset, c * in_rows + y1);
    __global float* out = ROW(dst, dst_step, dst_offset, c * out_rows + y);
#if PXR == 1
    int x0, x1;
    float lx;
    bilinear_coord(x, in_cols, out_cols, &x0, &x1, &lx);
    out[x] = lerp2(r0[x0], r0[x1], r1[x0], r1[x1], lx, ly);
#else
    intR x0v, x1v;
    floatR lx;
    bilinear_coords(x, in_cols, out_cols, &x0v, &x1v, &lx);
    int i0[PXR], i1[PXR];
    vstoreR(x0v, 0, i0);
    vstoreR(x1v, 0, i1);
    float a[PXR], b[PXR], e[PXR], d[PXR];
    for (int i = 0; i < PXR; ++i)
    {
        a[i] = r0[i0[i]];
        b[i] = r0[i1[i]];
        e[i] = r1[i0[i]];
        d[i] = r1[i1[i]];
    }
    STORE_ROW_PREFIX(lerp2R(vloadR(0, a), vloadR(0, b), vloadR(0, e), vloadR(0, d), lx, ly), PXR,
                     vstoreR, out, x, out_cols);
#endif
}
