// SPDX-License-Identifier: Apache-2.0
// OpenCV's own matchers as the evaluation tool and the benchmarks run them: one place for their
// parameters, so that accuracy tables and timings describe the same configurations.
#ifndef OPENCV_DT_EVAL_OPENCV_MATCHERS_HPP
#define OPENCV_DT_EVAL_OPENCV_MATCHERS_HPP

#include <opencv2/calib3d.hpp>

#include <algorithm>

namespace cv { namespace dt { namespace eval {

/** OpenCV's matchers need a multiple of 16 disparities. */
inline int roundUp16(int n)
{
    return std::max(16, (n + 15) / 16 * 16);
}

/** StereoSGBM (MODE_SGBM_3WAY or MODE_SGBM) with the parameters of OpenCV's
samples/cpp/stereo_match.cpp except blockSize 5: P1 = 8*cn*25, P2 = 32*cn*25, disp12MaxDiff 1,
preFilterCap 63, uniquenessRatio 10, speckleWindowSize 100, speckleRange 2 (px). */
inline Ptr<StereoSGBM> createSGBM(int mode, int ndisp, int channels)
{
    const int bs = 5;
    return StereoSGBM::create(0, roundUp16(ndisp), bs, 8 * channels * bs * bs,
                              32 * channels * bs * bs, 1, 63, 10, 100, 2, mode);
}

/** StereoBM for grayscale input: blockSize 15, XSOBEL prefilter cap 31, textureThreshold 10,
uniquenessRatio 15, speckleWindowSize 100, speckleRange 32 (= 2 px; BM counts in 1/16 px),
disp12MaxDiff 1. */
inline Ptr<StereoBM> createBM(int ndisp)
{
    Ptr<StereoBM> s = StereoBM::create(roundUp16(ndisp), 15);
    s->setPreFilterType(StereoBM::PREFILTER_XSOBEL);
    s->setPreFilterCap(31);
    s->setTextureThreshold(10);
    s->setUniquenessRatio(15);
    s->setSpeckleWindowSize(100);
    s->setSpeckleRange(32);
    s->setDisp12MaxDiff(1);
    return s;
}

}}}  // namespace cv::dt::eval

#endif
