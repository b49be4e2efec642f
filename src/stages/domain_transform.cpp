// SPDX-License-Identifier: Apache-2.0
// Stage 3: the four recursive domain-transform passes over every disparity slice
// (cl/domain_transform.cl). The C++ loops run all disparities of a pixel together (innermost,
// contiguous) and perform per cell exactly the kernel's operations, so both round alike.
#include "stages/stages.hpp"

#include "ocl/program.hpp"

#include <opencv2/core/utility.hpp>

namespace cv { namespace dt { namespace stages {

namespace {

// The recursion of cl/dt_recursion.h: cell `cur` linked to its neighbour's result `prev` by w.
inline float dtStep(float cur, float w, float prev)
{
    return cur + w * (prev - cur);
}

// One step for the n cells of a pixel at v (its disparities), from the neighbour's at prev.
inline void stepCells(float* v, const float* prev, float w, int n)
{
    for (int k = 0; k < n; ++k) v[k] = dtStep(v[k], w, prev[k]);
}

// Left-right, then right-left, along row y.
void horizontalPasses(Mat& volume, const Mat& wHor, int y, int D)
{
    float* v = volume.ptr<float>(y);
    const float* w = wHor.ptr<float>(y);
    for (int x = 1; x < wHor.cols; ++x) stepCells(v + x * D, v + (x - 1) * D, w[x], D);
    for (int x = wHor.cols - 2; x >= 0; --x) stepCells(v + x * D, v + (x + 1) * D, w[x + 1], D);
}

// Row y of a vertical pass over the columns `cols` from row `from` (y - 1: top-bottom, y + 1:
// bottom-top), linked by the weights of row `wRow`.
void verticalStep(Mat& volume, const Mat& wVert, const Range& cols, int y, int from, int wRow,
                  int D)
{
    float* v = volume.ptr<float>(y);
    const float* p = volume.ptr<float>(from);
    const float* w = wVert.ptr<float>(wRow);
    for (int x = cols.start; x < cols.end; ++x) stepCells(v + x * D, p + x * D, w[x], D);
}

}  // namespace

void domainTransform(Mat& volume, const Mat& wHor, const Mat& wVert, int numDisparities,
                     int iterations)
{
    const int D = numDisparities, rows = wHor.rows, cols = wHor.cols;
    CV_Assert(volume.type() == CV_32F && volume.rows == rows && volume.cols == cols * D);
    CV_Assert(wHor.type() == CV_32F && wVert.type() == CV_32F && wVert.size() == wHor.size());
    for (int it = 0; it < iterations; ++it)
    {
        parallel_for_(Range(0, rows), [&](const Range& r) {
            for (int y = r.start; y < r.end; ++y) horizontalPasses(volume, wHor, y, D);
        });
        // Vertical passes: each column chunk independently, rows in order.
        parallel_for_(Range(0, cols), [&](const Range& r) {
            for (int y = 1; y < rows; ++y) verticalStep(volume, wVert, r, y, y - 1, y, D);
            for (int y = rows - 2; y >= 0; --y) verticalStep(volume, wVert, r, y, y + 1, y + 1, D);
        });
    }
}

void domainTransform(UMat& volume, const UMat& wHor, const UMat& wVert, int numDisparities,
                     int iterations)
{
    const int D = numDisparities, rows = wHor.rows, cols = wHor.cols;
    CV_Assert(volume.type() == CV_32F && volume.rows == rows && volume.cols == cols * D);
    size_t gh[2] = { size_t(D), size_t(rows) }, gv[2] = { size_t(D), size_t(cols) };
    for (int it = 0; it < iterations; ++it)
    {
        // A cv::ocl::Kernel cannot be re-enqueued before its previous run ends: one per launch
        // (the program itself is cached).
        cv::ocl::Kernel kh = ocl::getKernel("domain_transform", "dt_horizontal");
        kh.args(cv::ocl::KernelArg::PtrReadWrite(volume), cv::ocl::KernelArg::PtrReadOnly(wHor),
                rows, cols, D);
        ocl::launch(kh, "dt_horizontal", 2, gh);
        cv::ocl::Kernel kv = ocl::getKernel("domain_transform", "dt_vertical");
        kv.args(cv::ocl::KernelArg::PtrReadWrite(volume), cv::ocl::KernelArg::PtrReadOnly(wVert),
                rows, cols, D);
        ocl::launch(kv, "dt_vertical", 2, gv);
    }
}

}}}  // namespace cv::dt::stages
