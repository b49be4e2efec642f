// Stage 2: classical edge weights of the domain transform, W_hor and W_vert in [0, 1].
//
// W_hor(x, y) is the weight of the link between (x-1, y) and (x, y); W_vert(x, y) the link
// between (x, y-1) and (x, y). A pixel without that neighbour (x = 0, y = 0) gets 0.
//   W = exp(-sqrt(2)/sigma_s * (1 + sigma_s/sigma_c * sum_c |I_c(p) - I_c(q)|))
// with intensities in 0..255 units. The learned CNN replaces this stage with the same outputs.
//
// Options (-D): CN  channels of the image (1 or 3), default 3.
#pragma OPENCL FP_CONTRACT OFF

#ifndef CN
#define CN 3
#endif

__kernel void edge_weights(__global const uchar* img, int img_step, int img_offset,
                           __global float* w_hor, __global float* w_vert, int rows, int cols,
                           float a, float b)  // a = sqrt(2)/sigma_s, b = a * sigma_s/sigma_c
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    __global const uchar* p = img + img_offset + y * img_step + x * CN;
    float wh = 0.0f, wv = 0.0f;
    if (x > 0)
    {
        int s = 0;
        for (int c = 0; c < CN; ++c) s += abs((int)p[c] - (int)p[c - CN]);
        wh = exp(-(a + b * (float)s));
    }
    if (y > 0)
    {
        int s = 0;
        for (int c = 0; c < CN; ++c) s += abs((int)p[c] - (int)p[c - img_step]);
        wv = exp(-(a + b * (float)s));
    }
    w_hor[y * cols + x] = wh;
    w_vert[y * cols + x] = wv;
}
