// Stage 2: classical edge weights of the domain transform, W_hor and W_vert in [0, 1].
//
// W_hor(x, y) is the weight of the link between (x-1, y) and (x, y); W_vert(x, y) the link
// between (x, y-1) and (x, y). A pixel without that neighbour (x = 0, y = 0) gets 0.
//   W = exp(-sqrt(2)/sigma_s * (1 + sigma_s/sigma_c * sum_c |I_c(p) - I_c(q)|))
// with intensities in 0..255 units. The learned CNN replaces this stage with the same outputs.
// W depends only on the integer sum of differences: edge_weights looks it up in a table.
//
// Options (-D): CN  channels of the image (1 or 3), default 3.
#pragma OPENCL FP_CONTRACT OFF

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

__kernel void edge_weights(__global const uchar* img, int img_step, int img_offset,
                           __global float* w_hor, __global float* w_vert, int rows, int cols,
                           __global const float* table)  // edge_weight_table's
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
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
