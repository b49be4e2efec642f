// SPDX-License-Identifier: Apache-2.0
// Stage 2: classical edge weights from image gradients (cl/edge_weights.cl).
#include "stages/stages.hpp"

#include "ocl/program.hpp"
#include "ocl/tuning.hpp"

#include <cmath>

namespace cv { namespace dt { namespace stages {

// W = exp(-(a + b * sum_c |dI_c|)), a = sqrt(2)/sigma_s, b = a * sigma_s/sigma_c = sqrt(2)/sigma_c.
void edgeWeightCoefficients(float sigmaSpatial, float sigmaColor, float& a, float& b)
{
    CV_Assert(sigmaSpatial > 0 && sigmaColor > 0);
    a = float(std::sqrt(2.0) / sigmaSpatial);
    b = float(std::sqrt(2.0) / sigmaColor);
}

void channelDifferences(const Mat& img, Mat& hor, Mat& vert)
{
    CV_Assert(img.depth() == CV_8U && (img.channels() == 1 || img.channels() == 3));
    const int cn = img.channels();
    hor.create(img.size(), CV_32S);
    vert.create(img.size(), CV_32S);
    for (int y = 0; y < img.rows; ++y)
    {
        const uchar* p = img.ptr<uchar>(y);
        const uchar* up = y > 0 ? img.ptr<uchar>(y - 1) : nullptr;
        int* h = hor.ptr<int>(y);
        int* v = vert.ptr<int>(y);
        for (int x = 0; x < img.cols; ++x)
        {
            int sh = 0, sv = 0;
            for (int c = 0; c < cn; ++c)
            {
                if (x > 0) sh += std::abs(int(p[x * cn + c]) - int(p[(x - 1) * cn + c]));
                if (up) sv += std::abs(int(p[x * cn + c]) - int(up[x * cn + c]));
            }
            h[x] = x > 0 ? sh : -1;
            v[x] = up ? sv : -1;
        }
    }
}

void edgeWeights(const Mat& img, float sigmaSpatial, float sigmaColor, Mat& wHor, Mat& wVert,
                 StageScratch<Mat>* scratch)
{
    float a, b;
    edgeWeightCoefficients(sigmaSpatial, sigmaColor, a, b);
    StageScratch<Mat> own;
    Mat& sh = (scratch ? *scratch : own).diffHor;
    Mat& sv = (scratch ? *scratch : own).diffVert;
    channelDifferences(img, sh, sv);
    wHor.create(img.size(), CV_32F);
    wVert.create(img.size(), CV_32F);
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
        {
            const int h = sh.at<int>(y, x), v = sv.at<int>(y, x);
            wHor.at<float>(y, x) = h < 0 ? 0.0f : std::exp(-(a + b * float(h)));
            wVert.at<float>(y, x) = v < 0 ? 0.0f : std::exp(-(a + b * float(v)));
        }
}

void edgeWeights(const UMat& img, float sigmaSpatial, float sigmaColor, UMat& wHor, UMat& wVert,
                 StageScratch<UMat>* scratch)
{
    CV_Assert(img.depth() == CV_8U && (img.channels() == 1 || img.channels() == 3));
    float a, b;
    edgeWeightCoefficients(sigmaSpatial, sigmaColor, a, b);
    wHor.create(img.size(), CV_32F);
    wVert.create(img.size(), CV_32F);
    const std::string opts = ocl::define("CN", img.channels());
    // exp(-(a + b s)) for every sum s of channel differences
    StageScratch<UMat> own;
    UMat& table = (scratch ? *scratch : own).edgeTable;
    table.create(1, 255 * img.channels() + 1, CV_32F);
    cv::ocl::Kernel kt = ocl::getKernel("edge_weights", "edge_weight_table", opts);
    kt.args(cv::ocl::KernelArg::PtrWriteOnly(table), a, b);
    const size_t entries[1] = { size_t(table.cols) };
    ocl::launch(kt, "edge_weight_table", 1, entries);
    // PIX_VEC pixels of a row per work-item (the device's tuning, see ocl/tuning.hpp).
    const int pixVec = ocl::pixelVec(cv::ocl::Device::getDefault());
    cv::ocl::Kernel k =
        ocl::getKernel("edge_weights", "edge_weights", opts + ocl::define("PIX_VEC", pixVec));
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(img), cv::ocl::KernelArg::PtrWriteOnly(wHor),
           cv::ocl::KernelArg::PtrWriteOnly(wVert), img.rows, img.cols,
           cv::ocl::KernelArg::PtrReadOnly(table));
    size_t global[2] = { size_t((img.cols + pixVec - 1) / pixVec), size_t(img.rows) };
    ocl::launch(k, "edge_weights", 2, global);
}

}}}  // namespace cv::dt::stages
