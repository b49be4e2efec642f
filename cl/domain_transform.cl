// Stage 3: domain-transform aggregation of every disparity slice of the volume, in place.
// Test reference only (PipelineParams::fused = false): compute() runs dt_fused.cl instead.
// Passes, in this order (W = 0 keeps a cell as it is, constant input stays constant exactly):
//   left-right  I(x) = I(x) + W_hor(x)   * (I(x-1) - I(x))
//   right-left  I(x) = I(x) + W_hor(x+1) * (I(x+1) - I(x))
//   top-bottom  I(y) = I(y) + W_vert(y)  * (I(y-1) - I(y))
//   bottom-top  I(y) = I(y) + W_vert(y+1)* (I(y+1) - I(y))
// (W(x) links x-1 and x, see edge_weights.cl.) Every pass is the recursion
// y = (1-W) I + W y_prev written so that it rounds the same on every device and in the C++ path.
// One work-item per (row, k) or (column, k), k = get_global_id(0): at each step neighbouring
// work-items touch neighbouring addresses. LR and RL run in one kernel while the row is hot
// (and TB and BT likewise): each (row, k) is independent, so the order of the passes is kept.
#pragma OPENCL FP_CONTRACT OFF

__kernel void dt_horizontal(__global float* volume, __global const float* w_hor,
                            int rows, int cols, int num_disp)
{
    int k = get_global_id(0), y = get_global_id(1);
    if (k >= num_disp || y >= rows) return;
    __global float* v = volume + (size_t)y * cols * num_disp + k;
    __global const float* w = w_hor + y * cols;
    float prev = v[0];
    for (int x = 1; x < cols; ++x)
    {
        float cur = v[(size_t)x * num_disp];
        prev = cur + w[x] * (prev - cur);
        v[(size_t)x * num_disp] = prev;
    }
    for (int x = cols - 2; x >= 0; --x)
    {
        float cur = v[(size_t)x * num_disp];
        prev = cur + w[x + 1] * (prev - cur);
        v[(size_t)x * num_disp] = prev;
    }
}

__kernel void dt_vertical(__global float* volume, __global const float* w_vert,
                          int rows, int cols, int num_disp)
{
    int k = get_global_id(0), x = get_global_id(1);
    if (k >= num_disp || x >= cols) return;
    size_t row_stride = (size_t)cols * num_disp;
    __global float* v = volume + (size_t)x * num_disp + k;
    __global const float* w = w_vert + x;
    float prev = v[0];
    for (int y = 1; y < rows; ++y)
    {
        float cur = v[y * row_stride];
        prev = cur + w[y * cols] * (prev - cur);
        v[y * row_stride] = prev;
    }
    for (int y = rows - 2; y >= 0; --y)
    {
        float cur = v[y * row_stride];
        prev = cur + w[(y + 1) * cols] * (prev - cur);
        v[y * row_stride] = prev;
    }
}
