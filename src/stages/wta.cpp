// SPDX-License-Identifier: Apache-2.0
// Stage 4: winner-takes-all with parabolic subpixel refinement (cl/wta.cl).
#include "stages/stages.hpp"

#include "ocl/program.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <limits>

namespace cv { namespace dt { namespace stages {

namespace {

// parabola_offset and wta_disparity of cl/matching_cost.h.
float parabolaOffset(float cm, float c0, float cp)
{
    const float denom = cm + cp - 2.0f * c0;
    return denom > 0.0f ? (cm - cp) / (2.0f * denom) : 0.0f;
}

float wtaDisparity(int minD, int best, int k0, int k1, float cm, float c0, float cp, bool subpixel)
{
    float d = float(minD + best);
    if (subpixel && best > k0 && best < k1) d += parabolaOffset(cm, c0, cp);
    return d;
}

}  // namespace

float peakRatio(float c1, float c2)
{
    return c2 > 0.0f && c2 < std::numeric_limits<float>::infinity() ? 1.0f - c1 / c2 : 0.0f;
}

float runnerUpCost(const float* c, int k0, int k1, int best)
{
    float r = std::numeric_limits<float>::infinity();
    for (int k = k0; k <= k1; ++k)
        if ((k < best - 1 || k > best + 1) && c[k] < r) r = c[k];
    return r;
}

void wta(const Mat& volume, Size size, const DisparityRange& range, bool subpixel, Mat& disp,
         Mat* peakRatioOut)
{
    const int rows = size.height, cols = size.width, D = range.numDisparities;
    const int minD = range.minDisparity;
    CV_Assert(volume.type() == CV_32F && volume.rows == rows && volume.cols == cols * D);
    disp.create(size, CV_32F);
    if (peakRatioOut) peakRatioOut->create(size, CV_32F);
    parallel_for_(Range(0, rows), [&](const Range& r) {
        for (int y = r.start; y < r.end; ++y)
        {
            float* out = disp.ptr<float>(y);
            float* ratio = peakRatioOut ? peakRatioOut->ptr<float>(y) : nullptr;
            for (int x = 0; x < cols; ++x)
            {
                const int k0 = std::max(0, x - (cols - 1) - minD);
                const int k1 = std::min(D - 1, x - minD);
                if (k0 > k1)
                {
                    out[x] = range.invalid();
                    if (ratio) ratio[x] = 0.0f;
                    continue;
                }
                const float* c = volume.ptr<float>(y) + size_t(x) * D;
                int best = k0;
                float bestCost = c[k0];
                for (int k = k0 + 1; k <= k1; ++k)
                    if (c[k] < bestCost)
                    {
                        bestCost = c[k];
                        best = k;
                    }
                out[x] = wtaDisparity(minD, best, k0, k1, c[std::max(best - 1, k0)], bestCost,
                                      c[std::min(best + 1, k1)], subpixel);
                if (ratio) ratio[x] = peakRatio(bestCost, runnerUpCost(c, k0, k1, best));
            }
        }
    });
}

void wta(const UMat& volume, Size size, const DisparityRange& range, bool subpixel, UMat& disp,
         UMat* peakRatioOut)
{
    const int D = range.numDisparities;
    CV_Assert(volume.type() == CV_32F && volume.rows == size.height &&
              volume.cols == size.width * D);
    disp.create(size, CV_32F);
    if (peakRatioOut) peakRatioOut->create(size, CV_32F);
    cv::ocl::Kernel k = ocl::getKernel("wta", "wta",
                                       ocl::define("SUBPIXEL", subpixel ? 1 : 0) +
                                           ocl::define("CONFIDENCE", peakRatioOut ? 1 : 0));
    ocl::argsWithOptionalOutput(k, peakRatioOut, cv::ocl::KernelArg::PtrReadOnly(volume),
                                cv::ocl::KernelArg::PtrWriteOnly(disp), size.height, size.width,
                                range.minDisparity, D);
    size_t global[2] = { size_t(size.width), size_t(size.height) };
    ocl::launch(k, "wta", 2, global);
}

}}}  // namespace cv::dt::stages
