// SPDX-License-Identifier: Apache-2.0
#include "fused_traffic.hpp"

namespace cv { namespace dt { namespace stages {

Traffic fusedTraffic(Size size, int channels, int numDisparities, int iterations,
                     const ocl::FusedTuning& tuning, bool columnLocal)
{
    const double px = double(size.area());
    const double V =
        px * ocl::paddedDisparities(tuning, numDisparities) * (tuning.halfStorage ? 2.0 : 4.0);
    const double img = 2.0 * px * channels, census = 2.0 * px * 8, w = px * 4, disp = px * 4;
    const double packed = 2.0 * px * 2 * (channels + 3);
    Traffic t;
    // pack_view reads the images and the census and writes both packed, 2 (channels + 3) bytes
    // a pixel (the padding not counted). cost_dt_horizontal: LR writes, RL reads and writes.
    // dt_vertical_wta: TB reads and writes, BT reads (with the columns in local memory: TB
    // reads). Each extra iteration: dt_vertical_stored + dt_horizontal_stored, two passes of
    // reads and writes each.
    t.volumeBytes = 3 * V + (columnLocal ? 1 : 3) * V + (iterations - 1) * 8 * V;
    t.otherBytes = (img + census + packed) + (packed + w) + (w + disp) + (iterations - 1) * 2 * w;
    return t;
}

Traffic simpleTraffic(Size size, int channels, int numDisparities, int iterations)
{
    const double px = double(size.area());
    const double V = px * numDisparities * 4.0;
    const double img = 2.0 * px * channels, census = 2.0 * px * 8, w = px * 4, disp = px * 4;
    Traffic t;
    // cost_volume writes; dt_horizontal and dt_vertical read and write in each of their two
    // passes; wta reads.
    t.volumeBytes = V + iterations * 8 * V + V;
    t.otherBytes = img + census + iterations * 2 * w + disp;
    return t;
}

}}}  // namespace cv::dt::stages
