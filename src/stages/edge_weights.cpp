// Stage 2: classical edge weights from image gradients (cl/edge_weights.cl).
#include "stages/stages.hpp"

#include "ocl/program.hpp"

#include <cmath>

namespace cv { namespace dt { namespace stages {

namespace {

// W = exp(-(a + b * sum_c |dI_c|)), a = sqrt(2)/sigma_s, b = a * sigma_s/sigma_c = sqrt(2)/sigma_c.
void coefficients(float sigmaSpatial, float sigmaColor, float& a, float& b)
{
    CV_Assert(sigmaSpatial > 0 && sigmaColor > 0);
    a = float(std::sqrt(2.0) / sigmaSpatial);
    b = float(std::sqrt(2.0) / sigmaColor);
}

}  // namespace

void edgeWeights(const Mat& img, float sigmaSpatial, float sigmaColor, Mat& wHor, Mat& wVert)
{
    CV_Assert(img.depth() == CV_8U && (img.channels() == 1 || img.channels() == 3));
    float a, b;
    coefficients(sigmaSpatial, sigmaColor, a, b);
    const int cn = img.channels();
    wHor.create(img.size(), CV_32F);
    wVert.create(img.size(), CV_32F);
    for (int y = 0; y < img.rows; ++y)
    {
        const uchar* p = img.ptr<uchar>(y);
        const uchar* up = y > 0 ? img.ptr<uchar>(y - 1) : nullptr;
        float* wh = wHor.ptr<float>(y);
        float* wv = wVert.ptr<float>(y);
        for (int x = 0; x < img.cols; ++x)
        {
            float h = 0.0f, v = 0.0f;
            if (x > 0)
            {
                int s = 0;
                for (int c = 0; c < cn; ++c) s += std::abs(int(p[x * cn + c]) - int(p[(x - 1) * cn + c]));
                h = std::exp(-(a + b * float(s)));
            }
            if (up)
            {
                int s = 0;
                for (int c = 0; c < cn; ++c) s += std::abs(int(p[x * cn + c]) - int(up[x * cn + c]));
                v = std::exp(-(a + b * float(s)));
            }
            wh[x] = h;
            wv[x] = v;
        }
    }
}

void edgeWeights(const UMat& img, float sigmaSpatial, float sigmaColor, UMat& wHor,
                    UMat& wVert)
{
    CV_Assert(img.depth() == CV_8U && (img.channels() == 1 || img.channels() == 3));
    float a, b;
    coefficients(sigmaSpatial, sigmaColor, a, b);
    wHor.create(img.size(), CV_32F);
    wVert.create(img.size(), CV_32F);
    const std::string opts = ocl::define("CN", img.channels());
    // exp(-(a + b s)) for every sum s of channel differences; the buffer pool recycles it.
    UMat table(1, 255 * img.channels() + 1, CV_32F);
    cv::ocl::Kernel kt = ocl::getKernel("edge_weights", "edge_weight_table", opts);
    kt.args(cv::ocl::KernelArg::PtrWriteOnly(table), a, b);
    const size_t entries[1] = { size_t(table.cols) };
    ocl::launch(kt, "edge_weight_table", 1, entries);
    cv::ocl::Kernel k = ocl::getKernel("edge_weights", "edge_weights", opts);
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(img), cv::ocl::KernelArg::PtrWriteOnly(wHor),
           cv::ocl::KernelArg::PtrWriteOnly(wVert), img.rows, img.cols,
           cv::ocl::KernelArg::PtrReadOnly(table));
    size_t global[2] = { size_t(img.cols), size_t(img.rows) };
    ocl::launch(k, "edge_weights", 2, global);
}

}}}  // namespace cv::dt::stages
