// SPDX-License-Identifier: Apache-2.0
// The confidence map from the winner-takes-all's peak ratio, the left-right check's labels and
// the final disparity, and the labels that send the low-confidence pixels to the fill's weighted
// median (cl/confidence.cl).
#include "stages/stages.hpp"

#include "ocl/program.hpp"

namespace cv { namespace dt { namespace stages {

namespace {

template <class M> void checkConfidenceInputs(const M& peakRatio, const M* labels, const M& disp)
{
    CV_Assert(peakRatio.type() == CV_32F && disp.type() == CV_32F &&
              peakRatio.size() == disp.size());
    CV_Assert(!labels || (labels->type() == CV_8UC1 && labels->size() == disp.size()));
}

template <class M> void checkLowConfidenceInputs(const M& labels, const M& peakRatio)
{
    CV_Assert(labels.type() == CV_8UC1 && peakRatio.type() == CV_32F &&
              labels.size() == peakRatio.size());
}

}  // namespace

void lowConfidenceLabels(const Mat& labels, const Mat& peakRatio, float minConfidence, Mat& out)
{
    checkLowConfidenceInputs(labels, peakRatio);
    out.create(labels.size(), CV_8UC1);
    for (int y = 0; y < labels.rows; ++y)
        for (int x = 0; x < labels.cols; ++x)
        {
            const uchar label = labels.at<uchar>(y, x);
            const bool low = label == LABEL_CORRECT && peakRatio.at<float>(y, x) < minConfidence;
            out.at<uchar>(y, x) = low ? uchar(LABEL_MISMATCH) : label;
        }
}

void lowConfidenceLabels(const UMat& labels, const UMat& peakRatio, float minConfidence, UMat& out)
{
    checkLowConfidenceInputs(labels, peakRatio);
    out.create(labels.size(), CV_8UC1);
    cv::ocl::Kernel k = ocl::getKernel("confidence", "low_confidence_labels", "");
    using cv::ocl::KernelArg;
    int i = k.set(0, KernelArg::PtrReadOnly(labels));
    i = k.set(i, KernelArg::PtrReadOnly(peakRatio));
    i = k.set(i, KernelArg::PtrWriteOnly(out));
    i = k.set(i, labels.rows);
    i = k.set(i, labels.cols);
    k.set(i, minConfidence);
    const size_t g[2] = { size_t(labels.cols), size_t(labels.rows) };
    ocl::launch(k, "low_confidence_labels", 2, g);
}

void confidence(const Mat& peakRatio, const Mat* labels, const Mat& disp,
                const DisparityRange& range, Mat& conf)
{
    checkConfidenceInputs(peakRatio, labels, disp);
    conf.create(disp.size(), CV_32F);
    const float lo = range.lowestValid();
    for (int y = 0; y < disp.rows; ++y)
        for (int x = 0; x < disp.cols; ++x)
        {
            const bool matched =
                disp.at<float>(y, x) >= lo && (!labels || labels->at<uchar>(y, x) == LABEL_CORRECT);
            conf.at<float>(y, x) = matched ? peakRatio.at<float>(y, x) : 0.0f;
        }
}

void confidence(const UMat& peakRatio, const UMat* labels, const UMat& disp,
                const DisparityRange& range, UMat& conf)
{
    checkConfidenceInputs(peakRatio, labels, disp);
    conf.create(disp.size(), CV_32F);
    cv::ocl::Kernel k =
        ocl::getKernel("confidence", "confidence", ocl::define("LR_CHECK", labels ? 1 : 0));
    using cv::ocl::KernelArg;
    int i = k.set(0, KernelArg::PtrReadOnly(peakRatio));
    i = k.set(i, KernelArg::PtrReadOnly(disp));
    i = k.set(i, KernelArg::PtrWriteOnly(conf));
    i = k.set(i, disp.rows);
    i = k.set(i, disp.cols);
    i = k.set(i, range.minDisparity);
    if (labels) k.set(i, KernelArg::PtrReadOnly(*labels));  // the LR_CHECK kernel's last argument
    const size_t g[2] = { size_t(disp.cols), size_t(disp.rows) };
    ocl::launch(k, "confidence", 2, g);
}

}}}  // namespace cv::dt::stages
