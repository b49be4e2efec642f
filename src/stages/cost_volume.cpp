// SPDX-License-Identifier: Apache-2.0
// Stage 1: grayscale, census and the cost volume. C++ reference and OpenCL launchers of
// cl/cost_volume.cl; both compute every value with the same integer and float operations.
#include "stages/stages.hpp"

#include "ocl/program.hpp"
#include "ocl/tuning.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>

namespace cv { namespace dt { namespace stages {

namespace {

std::string costOptions(int channels, int window)
{
    return ocl::define("CN", channels) + ocl::define("CENSUS_R", window / 2);
}

}  // namespace

void grayscale(const Mat& src, Mat& gray)
{
    CV_Assert(src.depth() == CV_8U && (src.channels() == 1 || src.channels() == 3));
    gray.create(src.size(), CV_8UC1);
    if (src.channels() == 1)
    {
        src.copyTo(gray);
        return;
    }
    for (int y = 0; y < src.rows; ++y)
    {
        const uchar* p = src.ptr<uchar>(y);
        uchar* g = gray.ptr<uchar>(y);
        for (int x = 0; x < src.cols; ++x, p += 3)
            g[x] = uchar((p[0] * 1868u + p[1] * 9617u + p[2] * 4899u + (1u << 13)) >> 14);
    }
}

void grayscale(const UMat& src, UMat& gray)
{
    CV_Assert(src.depth() == CV_8U && (src.channels() == 1 || src.channels() == 3));
    gray.create(src.size(), CV_8UC1);
    // PIX_VEC pixels of a row per work-item (the device's tuning, see ocl/tuning.hpp).
    const int pixVec = ocl::pixelVec(cv::ocl::Device::getDefault());
    cv::ocl::Kernel k =
        ocl::getKernel("cost_volume", "grayscale",
                       costOptions(src.channels(), 7) + ocl::define("PIX_VEC", pixVec));
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(src), cv::ocl::KernelArg::PtrWriteOnly(gray),
           src.rows, src.cols);
    size_t global[2] = { size_t((src.cols + pixVec - 1) / pixVec), size_t(src.rows) };
    ocl::launch(k, "grayscale", 2, global);
}

void census(const Mat& gray, int window, Mat& bits)
{
    CV_Assert(gray.type() == CV_8UC1 && window % 2 == 1 && window >= 3 && window <= 7);
    const int r = window / 2, rows = gray.rows, cols = gray.cols;
    bits.create(gray.size(), CV_32SC2);
    parallel_for_(Range(0, rows), [&](const Range& range) {
        for (int y = range.start; y < range.end; ++y)
        {
            uint64* out = bits.ptr<uint64>(y);
            for (int x = 0; x < cols; ++x)
            {
                const uchar c = gray.at<uchar>(y, x);
                uint64 b = 0;
                for (int dy = -r; dy <= r; ++dy)
                {
                    const uchar* row = gray.ptr<uchar>(std::min(std::max(y + dy, 0), rows - 1));
                    for (int dx = -r; dx <= r; ++dx)
                    {
                        if (dx == 0 && dy == 0) continue;
                        b = (b << 1) | uint64(row[std::min(std::max(x + dx, 0), cols - 1)] < c);
                    }
                }
                out[x] = b;
            }
        }
    });
}

void census(const UMat& gray, int window, UMat& bits)
{
    CV_Assert(gray.type() == CV_8UC1 && gray.isContinuous() && window % 2 == 1 && window >= 3 &&
              window <= 7);
    bits.create(gray.size(), CV_32SC2);
    // PIX_VEC pixels of a row per work-item (the device's tuning, see ocl/tuning.hpp).
    const int pixVec = ocl::pixelVec(cv::ocl::Device::getDefault());
    cv::ocl::Kernel k = ocl::getKernel("cost_volume", "census",
                                       costOptions(1, window) + ocl::define("PIX_VEC", pixVec));
    k.args(cv::ocl::KernelArg::PtrReadOnly(gray), cv::ocl::KernelArg::PtrWriteOnly(bits), gray.rows,
           gray.cols);
    size_t global[2] = { size_t((gray.cols + pixVec - 1) / pixVec), size_t(gray.rows) };
    ocl::launch(k, "census", 2, global);
}

void costVolume(const Mat& left, const Mat& right, const Mat& censusLeft, const Mat& censusRight,
                int window, const DisparityRange& range, float alpha, Mat& volume)
{
    const int rows = left.rows, cols = left.cols, cn = left.channels(), D = range.numDisparities;
    CV_Assert(left.type() == right.type() && left.size() == right.size());
    CV_Assert(censusLeft.size() == left.size() && censusRight.size() == left.size());
    const int bitsCount = window * window - 1;
    const float sadScale = 1.0f / (255.0f * float(cn)), hamScale = 1.0f / float(bitsCount);
    // MATCH_COST of cl/matching_cost.h: the two weights rounded to float, then one multiply each
    const float sadWeight = alpha * sadScale, hamWeight = (1.0f - alpha) * hamScale;
    volume.create(rows, cols * D, CV_32F);
    parallel_for_(Range(0, rows), [&](const Range& r) {
        for (int y = r.start; y < r.end; ++y)
        {
            const uchar* pl = left.ptr<uchar>(y);
            const uchar* pr = right.ptr<uchar>(y);
            const uint64* cl = censusLeft.ptr<uint64>(y);
            const uint64* cr = censusRight.ptr<uint64>(y);
            float* v = volume.ptr<float>(y);
            for (int x = 0; x < cols; ++x)
                for (int k = 0; k < D; ++k)
                {
                    const int d = range.minDisparity + k;
                    // The nearest column whose match is inside; slices with no match at all
                    // (|d| >= cols, never valid in the WTA) read clamped pixels, as the fused
                    // kernels' lane_cost does, instead of reading outside the rows.
                    const int xl = std::clamp(
                        std::min(std::max(x, std::max(d, 0)), std::min(cols - 1, cols - 1 + d)), 0,
                        cols - 1);
                    const int xr = std::clamp(xl - d, 0, cols - 1);
                    int sad = 0;
                    for (int c = 0; c < cn; ++c)
                        sad += std::abs(int(pl[xl * cn + c]) - int(pr[xr * cn + c]));
                    const int ham = __builtin_popcountll(cl[xl] ^ cr[xr]);
                    v[x * D + k] = float(sad) * sadWeight + float(ham) * hamWeight;
                }
        }
    });
}

void costVolume(const UMat& left, const UMat& right, const UMat& censusLeft,
                const UMat& censusRight, int window, const DisparityRange& range, float alpha,
                UMat& volume)
{
    const int rows = left.rows, cols = left.cols, D = range.numDisparities;
    CV_Assert(left.type() == right.type() && left.size() == right.size());
    volume.create(rows, cols * D, CV_32F);
    cv::ocl::Kernel k =
        ocl::getKernel("cost_volume", "cost_volume", costOptions(left.channels(), window));
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(left), cv::ocl::KernelArg::ReadOnlyNoSize(right),
           cv::ocl::KernelArg::PtrReadOnly(censusLeft),
           cv::ocl::KernelArg::PtrReadOnly(censusRight), cv::ocl::KernelArg::PtrWriteOnly(volume),
           rows, cols, range.minDisparity, D, alpha);
    size_t global[3] = { size_t(D), size_t(cols), size_t(rows) };
    ocl::launch(k, "cost_volume", 3, global);
}

}}}  // namespace cv::dt::stages
