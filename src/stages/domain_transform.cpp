// Stage 3: the four recursive domain-transform passes over every disparity slice
// (cl/domain_transform.cl). The C++ loops run all disparities of a pixel together (innermost,
// contiguous) and perform per cell exactly the kernel's operations, so both round alike.
#include "stages/stages.hpp"

#include "ocl/program.hpp"

#include <opencv2/core/utility.hpp>

namespace cv { namespace dt { namespace stages {

void domainTransform(Mat& volume, const Mat& wHor, const Mat& wVert, int numDisparities,
                     int iterations)
{
    const int D = numDisparities, rows = wHor.rows, cols = wHor.cols;
    CV_Assert(volume.type() == CV_32F && volume.rows == rows && volume.cols == cols * D);
    CV_Assert(wHor.type() == CV_32F && wVert.type() == CV_32F && wVert.size() == wHor.size());
    for (int it = 0; it < iterations; ++it)
    {
        parallel_for_(Range(0, rows), [&](const Range& r) {
            for (int y = r.start; y < r.end; ++y)
            {
                float* v = volume.ptr<float>(y);
                const float* w = wHor.ptr<float>(y);
                for (int x = 1; x < cols; ++x)          // left-right
                    for (int k = 0; k < D; ++k)
                    {
                        float cur = v[x * D + k];
                        v[x * D + k] = cur + w[x] * (v[(x - 1) * D + k] - cur);
                    }
                for (int x = cols - 2; x >= 0; --x)     // right-left
                    for (int k = 0; k < D; ++k)
                    {
                        float cur = v[x * D + k];
                        v[x * D + k] = cur + w[x + 1] * (v[(x + 1) * D + k] - cur);
                    }
            }
        });
        // Vertical passes: each column chunk independently, rows in order.
        parallel_for_(Range(0, cols), [&](const Range& r) {
            for (int y = 1; y < rows; ++y)              // top-bottom
            {
                float* v = volume.ptr<float>(y);
                const float* p = volume.ptr<float>(y - 1);
                const float* w = wVert.ptr<float>(y);
                for (int x = r.start; x < r.end; ++x)
                {
                    const float wx = w[x];
                    for (int i = x * D; i < (x + 1) * D; ++i)
                    {
                        float cur = v[i];
                        v[i] = cur + wx * (p[i] - cur);
                    }
                }
            }
            for (int y = rows - 2; y >= 0; --y)         // bottom-top
            {
                float* v = volume.ptr<float>(y);
                const float* p = volume.ptr<float>(y + 1);
                const float* w = wVert.ptr<float>(y + 1);
                for (int x = r.start; x < r.end; ++x)
                {
                    const float wx = w[x];
                    for (int i = x * D; i < (x + 1) * D; ++i)
                    {
                        float cur = v[i];
                        v[i] = cur + wx * (p[i] - cur);
                    }
                }
            }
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
