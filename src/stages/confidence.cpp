// The confidence map from the winner-takes-all's peak ratio, the left-right check's labels and
// the final disparity (cl/confidence.cl).
#include "stages/stages.hpp"

#include "ocl/program.hpp"

namespace cv { namespace dt { namespace stages {

namespace {

void checkConfidenceInputs(Size ratio, int ratioType, Size disp, int dispType, const Size* labels,
                           int labelsType)
{
    CV_Assert(ratioType == CV_32F && dispType == CV_32F && ratio == disp);
    CV_Assert(!labels || (labelsType == CV_8UC1 && *labels == disp));
}

}  // namespace

void confidence(const Mat& peakRatio, const Mat* labels, const Mat& disp,
                const DisparityRange& range, Mat& conf)
{
    const Size ls = labels ? labels->size() : Size();
    checkConfidenceInputs(peakRatio.size(), peakRatio.type(), disp.size(), disp.type(),
                          labels ? &ls : nullptr, labels ? labels->type() : 0);
    conf.create(disp.size(), CV_32F);
    const float lo = float(range.minDisparity) - 0.5f;
    for (int y = 0; y < disp.rows; ++y)
        for (int x = 0; x < disp.cols; ++x)
        {
            const bool matched = disp.at<float>(y, x) >= lo &&
                                 (!labels || labels->at<uchar>(y, x) == LABEL_CORRECT);
            conf.at<float>(y, x) = matched ? peakRatio.at<float>(y, x) : 0.0f;
        }
}

void confidence(const UMat& peakRatio, const UMat* labels, const UMat& disp,
                const DisparityRange& range, UMat& conf)
{
    const Size ls = labels ? labels->size() : Size();
    checkConfidenceInputs(peakRatio.size(), peakRatio.type(), disp.size(), disp.type(),
                          labels ? &ls : nullptr, labels ? labels->type() : 0);
    conf.create(disp.size(), CV_32F);
    cv::ocl::Kernel k = ocl::getKernel("confidence", "confidence",
                                       ocl::define("LR_CHECK", labels ? 1 : 0));
    using cv::ocl::KernelArg;
    if (labels)
        k.args(KernelArg::PtrReadOnly(peakRatio), KernelArg::PtrReadOnly(disp),
               KernelArg::PtrWriteOnly(conf), disp.rows, disp.cols, range.minDisparity,
               KernelArg::PtrReadOnly(*labels));
    else
        k.args(KernelArg::PtrReadOnly(peakRatio), KernelArg::PtrReadOnly(disp),
               KernelArg::PtrWriteOnly(conf), disp.rows, disp.cols, range.minDisparity);
    const size_t g[2] = { size_t(disp.cols), size_t(disp.rows) };
    ocl::launch(k, "confidence", 2, g);
}

}}}  // namespace cv::dt::stages
