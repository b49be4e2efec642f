// The layers of the HED-style edge CNN (src/stages/edge_cnn.hpp, docs/weights-format.md).
//
// Every kernel checks every global id against its range (OpenCV rounds global sizes up).
// Feature maps are CV_32F CHW: plane c of a map with H rows is rows [c*H, (c+1)*H); every map
// is passed as (pointer, step in bytes, offset in bytes) so that views into larger maps work.
// Bilinear resampling is PyTorch's align_corners=False: src = (dst + 0.5) * in/out - 0.5,
// clamped to [0, in-1]; the C++ reference computes it with the same float operations.
//
// Options (-D): TW, TH  tile of the 3x3 convolution (work-group TW x TH), default 16 x 8;
//               KO      output channels per work-item of the convolutions, default 8;
//               KI      input planes staged per barrier by the 3x3 convolution, default 4.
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

#define ROW(base, step, offset, r) ((__global float*)((base) + (offset) + (r) * (step)))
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

// 8-bit image (cn channels) -> 3 planes at out_rows x out_cols; model channel c reads image
// channel map_c, x = (p - mean_c) * scale per pixel, then bilinear downsampling.
__kernel void cnn_input(__global const uchar* img, int img_step, int img_offset, int in_rows,
                        int in_cols, int cn, __global uchar* dst, int dst_step, int dst_offset,
                        int out_rows, int out_cols, int map0, int map1, int map2, float mean0,
                        float mean1, float mean2, float scale)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= out_cols || y >= out_rows) return;
    int x0, x1, y0, y1;
    float lx, ly;
    bilinear_coord(x, in_cols, out_cols, &x0, &x1, &lx);
    bilinear_coord(y, in_rows, out_rows, &y0, &y1, &ly);
    __global const uchar* r0 = img + img_offset + y0 * img_step;
    __global const uchar* r1 = img + img_offset + y1 * img_step;
    int maps[3] = { map0, map1, map2 };
    float means[3] = { mean0, mean1, mean2 };
    for (int c = 0; c < 3; ++c)
    {
        int m = maps[c];
        float a = ((float)r0[x0 * cn + m] - means[c]) * scale;
        float b = ((float)r0[x1 * cn + m] - means[c]) * scale;
        float e = ((float)r1[x0 * cn + m] - means[c]) * scale;
        float d = ((float)r1[x1 * cn + m] - means[c]) * scale;
        ROW(dst, dst_step, dst_offset, c * out_rows + y)[x] = lerp2(a, b, e, d, lx, ly);
    }
}

// 3x3 convolution (zero padding 1) + bias + ReLU. Work-group TW x TH pixels; each work-item
// computes KO output channels (dimension 2 enumerates the groups of KO). KI input planes at a
// time are staged through local memory with their one-pixel halo.
__kernel __attribute__((reqd_work_group_size(TW, TH, 1)))
void cnn_conv3x3_relu(__global const uchar* src, int src_step, int src_offset,
                      __global uchar* dst, int dst_step, int dst_offset,
                      __global const float* weight, __global const float* bias, int cin,
                      int cout, int rows, int cols)
{
    __local float tile[KI][TH + 2][TW + 2];
    const int lx = get_local_id(0), ly = get_local_id(1);
    const int gx0 = get_group_id(0) * TW, gy0 = get_group_id(1) * TH;
    const int x = gx0 + lx, y = gy0 + ly;
    const int co0 = get_group_id(2) * KO;  // < cout: dimension 2 is launched exactly
    float acc[KO];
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
    for (int k = 0; k < KO; ++k)
    {
        int co = co0 + k;
        if (co < cout) ROW(dst, dst_step, dst_offset, co * rows + y)[x] = fmax(acc[k] + bias[co], 0.0f);
    }
}

// 2x2 max-pool, stride 2, floor (out = in/2). Dimension 2: the channel.
__kernel void cnn_maxpool2(__global const uchar* src, int src_step, int src_offset, int in_rows,
                           __global uchar* dst, int dst_step, int dst_offset, int out_rows,
                           int out_cols, int channels)
{
    int x = get_global_id(0), y = get_global_id(1), c = get_global_id(2);
    if (x >= out_cols || y >= out_rows || c >= channels) return;
    __global const float* r0 = CROW(src, src_step, src_offset, c * in_rows + 2 * y);
    __global const float* r1 = CROW(src, src_step, src_offset, c * in_rows + 2 * y + 1);
    float m = fmax(fmax(r0[2 * x], r0[2 * x + 1]), fmax(r1[2 * x], r1[2 * x + 1]));
    ROW(dst, dst_step, dst_offset, c * out_rows + y)[x] = m;
}

// 1x1 convolution + bias, KO output channels per work-item (dimension 2). act 1: the fuse
// layer's W = exp(-sigma * sigmoid(z)).
__kernel void cnn_conv1x1(__global const uchar* src, int src_step, int src_offset,
                          __global uchar* dst, int dst_step, int dst_offset,
                          __global const float* weight, __global const float* bias, int cin,
                          int cout, int rows, int cols, int act, float sigma)
{
    int x = get_global_id(0), y = get_global_id(1);
    int co0 = get_global_id(2) * KO;
    if (x >= cols || y >= rows || co0 >= cout) return;
    float acc[KO];
    for (int k = 0; k < KO; ++k) acc[k] = 0.0f;
    for (int ci = 0; ci < cin; ++ci)
    {
        float v = CROW(src, src_step, src_offset, ci * rows + y)[x];
        for (int k = 0; k < KO; ++k)
        {
            int co = min(co0 + k, cout - 1);
            acc[k] += weight[co * cin + ci] * v;
        }
    }
    for (int k = 0; k < KO; ++k)
    {
        int co = co0 + k;
        if (co >= cout) break;
        float z = acc[k] + bias[co];
        if (act == 1)
        {
            float e = 1.0f / (1.0f + exp(-z));
            z = exp(-sigma * e);
        }
        ROW(dst, dst_step, dst_offset, co * rows + y)[x] = z;
    }
}

// Bilinear resize of every plane (dimension 2: the channel) from in_rows x in_cols.
__kernel void cnn_resize(__global const uchar* src, int src_step, int src_offset, int in_rows,
                         int in_cols, __global uchar* dst, int dst_step, int dst_offset,
                         int out_rows, int out_cols, int channels)
{
    int x = get_global_id(0), y = get_global_id(1), c = get_global_id(2);
    if (x >= out_cols || y >= out_rows || c >= channels) return;
    int x0, x1, y0, y1;
    float lx, ly;
    bilinear_coord(x, in_cols, out_cols, &x0, &x1, &lx);
    bilinear_coord(y, in_rows, out_rows, &y0, &y1, &ly);
    __global const float* r0 = CROW(src, src_step, src_offset, c * in_rows + y0);
    __global const float* r1 = CROW(src, src_step, src_offset, c * in_rows + y1);
    ROW(dst, dst_step, dst_offset, c * out_rows + y)[x] = lerp2(r0[x0], r0[x1], r1[x0], r1[x1], lx, ly);
}
