// SPDX-License-Identifier: Apache-2.0
// The confidence map (StereoDTMatcher::getConfidenceMap): the left view's winner-takes-all
// confidence (peak_ratio of matching_cost.h, from wta.cl or dt_fused.cl with CONFIDENCE) where
// the final disparity is that view's own match, 0 where it is not: pixels the left-right check
// rejected (their disparity was filled in) and pixels without a disparity.
//
// low_confidence_labels: the labels the fill's weighted median reads (lr_check.cl's, 0 =
// correct), where also the correct pixels whose peak ratio is below min_confidence count as
// mismatched (1), so that the weighted median smooths them too.
//
// Options (-D): LR_CHECK  1: the kernel takes a last argument `labels` (lr_check.cl's, 0 =
//                         correct) and keeps only the correct pixels' ratio. Default 0.
#ifndef LR_CHECK
#define LR_CHECK 0
#endif

__kernel void confidence(__global const float* peak_ratio, __global const float* disp,
                         __global float* conf, int rows, int cols, int min_disp
#if LR_CHECK
                         ,
                         __global const uchar* labels
#endif
)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    int i = y * cols + x;
    bool matched = disp[i] >= (float)min_disp - 0.5f;
#if LR_CHECK
    matched = matched && labels[i] == 0;
#endif
    conf[i] = matched ? peak_ratio[i] : 0.0f;
}

__kernel void low_confidence_labels(__global const uchar* labels, __global const float* peak_ratio,
                                    __global uchar* out, int rows, int cols, float min_confidence)
{
    int x = get_global_id(0), y = get_global_id(1);
    if (x >= cols || y >= rows) return;
    int i = y * cols + x;
    uchar label = labels[i];
    out[i] = label == 0 && peak_ratio[i] < min_confidence ? (uchar)1 : label;
}
