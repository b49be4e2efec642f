// SPDX-License-Identifier: Apache-2.0
// Frame parameters for the tests that run src/pipeline.hpp directly.
#ifndef OPENCV_DT_TEST_PIPELINE_CASES_HPP
#define OPENCV_DT_TEST_PIPELINE_CASES_HPP

#include "pipeline.hpp"

namespace dttest {

/** Census 7, alpha 0.43, one DT iteration, subpixel, left-right check + fill (max diff 1),
median 5, classical weights (sigmas 60), the fused kernels. */
inline cv::dt::PipelineParams frameParams(int numDisparities)
{
    cv::dt::PipelineParams p;
    p.range.minDisparity = 0;
    p.range.numDisparities = numDisparities;
    p.censusWindow = 7;
    p.alpha = 0.43f;
    p.sigmaSpatial = p.sigmaColor = 60.0f;
    p.dtIterations = 1;
    p.subpixel = true;
    p.lrCheck = true;
    p.maxDiff = 1.0f;
    p.medianSize = 5;
    return p;
}

}  // namespace dttest

#endif
