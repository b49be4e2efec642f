// Stage 5: left-right consistency check, MC-CNN style interpolation of the pixels that fail it,
// the median post-filter and the conversion to the output type.
//
// Disparities are float pixels; a value below min_disp - 0.5 means "no disparity" (the stages
// write exactly min_disp - 1). Labels: 0 = correct, 1 = mismatch, 2 = occlusion (or no value).
// Options (-D): MEDIAN_R  radius of the median window (1 or 2), default 1.
#pragma OPENCL FP_CONTRACT OFF

#ifndef MEDIAN_R
#define MEDIAN_R 1
#endif
#define LABEL_CORRECT 0
#define LABEL_MISMATCH 1
#define LABEL_OCCLUSION 2

// Correct when |dL(x) - dR(x - dL(x))| <= max_diff (subpixel values as they are). Otherwise a
// mismatch when some other integer disparity d of the range is consistent
// (|d - dR(x - d)| <= max_diff), else an occlusion.
__kernel void lr_check(__global const float* disp_left, __global const float* disp_right,
                       __global uchar* label, int rows, int cols, int min_disp, int num_disp,
                       float max_diff)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    __global const float* dr = disp_right + y * cols;
    float invalid_below = (float)min_disp - 0.5f;
    float dl = disp_left[y * cols + x];
    uchar l = LABEL_OCCLUSION;
    if (dl >= invalid_below)
    {
        int xr = (int)rint((float)x - dl);
        if (xr >= 0 && xr < cols && dr[xr] >= invalid_below &&
            fabs(dl - dr[xr]) <= max_diff)
            l = LABEL_CORRECT;
        else
        {
            for (int k = 0; k < num_disp; ++k)
            {
                int d = min_disp + k, xx = x - d;
                if (xx < 0 || xx >= cols) continue;
                if (dr[xx] >= invalid_below && fabs((float)d - dr[xx]) <= max_diff)
                {
                    l = LABEL_MISMATCH;
                    break;
                }
            }
        }
    }
    label[y * cols + x] = l;
}

// Interpolation (MC-CNN): an occluded pixel takes the nearest correct pixel to its left (the
// background), or to its right when there is none on the left; a mismatched pixel takes the
// median (lower median) of the nearest correct pixels along 16 directions, or the occlusion rule
// when no direction finds one; a pixel whose row has no correct pixel at all keeps its own value.
// Reads only pixels labelled correct (and the pixel itself), so every pixel is independent.
__constant float dir_x[16] = { 1.0f, 0.9238795f, 0.7071068f, 0.3826834f, 0.0f, -0.3826834f,
                               -0.7071068f, -0.9238795f, -1.0f, -0.9238795f, -0.7071068f,
                               -0.3826834f, 0.0f, 0.3826834f, 0.7071068f, 0.9238795f };
__constant float dir_y[16] = { 0.0f, 0.3826834f, 0.7071068f, 0.9238795f, 1.0f, 0.9238795f,
                               0.7071068f, 0.3826834f, 0.0f, -0.3826834f, -0.7071068f,
                               -0.9238795f, -1.0f, -0.9238795f, -0.7071068f, -0.3826834f };

__kernel void fill(__global const float* disp, __global const uchar* label, __global float* out,
                   int rows, int cols)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    int idx = y * cols + x;
    uchar l = label[idx];
    if (l == LABEL_CORRECT) { out[idx] = disp[idx]; return; }
    float result = disp[idx];
    bool found = false;
    if (l == LABEL_MISMATCH)
    {
        float v[16];
        int n = 0;
        for (int i = 0; i < 16; ++i)
        {
            for (int r = 1;; ++r)
            {
                int xx = x + (int)rint(dir_x[i] * (float)r);
                int yy = y + (int)rint(dir_y[i] * (float)r);
                if (xx < 0 || yy < 0 || xx >= cols || yy >= rows) break;
                if (label[yy * cols + xx] == LABEL_CORRECT)
                {
                    float val = disp[yy * cols + xx];
                    int j = n++;
                    while (j > 0 && v[j - 1] > val) { v[j] = v[j - 1]; --j; }  // insertion sort
                    v[j] = val;
                    break;
                }
            }
        }
        if (n > 0) { result = v[(n - 1) / 2]; found = true; }
    }
    if (!found)
    {
        for (int xx = x - 1; xx >= 0 && !found; --xx)
            if (label[y * cols + xx] == LABEL_CORRECT) { result = disp[y * cols + xx]; found = true; }
        for (int xx = x + 1; xx < cols && !found; ++xx)
            if (label[y * cols + xx] == LABEL_CORRECT) { result = disp[y * cols + xx]; found = true; }
    }
    out[idx] = result;
}

// Median of the valid values of the (2R+1)^2 window, clipped at the image border (lower median
// for an even count). A pixel without a disparity keeps none.
__kernel void median(__global const float* src, __global float* dst, int rows, int cols,
                     int min_disp)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    float invalid_below = (float)min_disp - 0.5f;
    float c = src[y * cols + x];
    if (c < invalid_below) { dst[y * cols + x] = c; return; }
    float v[(2 * MEDIAN_R + 1) * (2 * MEDIAN_R + 1)];
    int n = 0;
    for (int yy = max(0, y - MEDIAN_R); yy <= min(rows - 1, y + MEDIAN_R); ++yy)
        for (int xx = max(0, x - MEDIAN_R); xx <= min(cols - 1, x + MEDIAN_R); ++xx)
        {
            float val = src[yy * cols + xx];
            if (val < invalid_below) continue;
            int j = n++;
            while (j > 0 && v[j - 1] > val) { v[j] = v[j - 1]; --j; }
            v[j] = val;
        }
    dst[y * cols + x] = v[(n - 1) / 2];
}

// Float pixels -> CV_16S (x16, rounded to nearest even) or CV_32F, into a possibly ROI output.
__kernel void to_disp16s(__global const float* src, __global uchar* dst, int dst_step,
                         int dst_offset, int rows, int cols, int min_disp)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    float d = src[y * cols + x];
    short v = d < (float)min_disp - 0.5f ? (short)((min_disp - 1) * 16)
                                         : convert_short_sat_rte(d * 16.0f);
    *(__global short*)(dst + dst_offset + y * dst_step + x * 2) = v;
}

__kernel void to_disp32f(__global const float* src, __global uchar* dst, int dst_step,
                         int dst_offset, int rows, int cols, int min_disp)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    float d = src[y * cols + x];
    *(__global float*)(dst + dst_offset + y * dst_step + x * 4) =
        d < (float)min_disp - 0.5f ? (float)(min_disp - 1) : d;
}
