// SPDX-License-Identifier: Apache-2.0
// frame_loop: runs the sample's matcher over every frame of a FrameSource and times it.
#ifndef OPENCV_DT_SAMPLES_FRAME_LOOP_HPP
#define OPENCV_DT_SAMPLES_FRAME_LOOP_HPP

#include "frame_source.hpp"

#include <functional>

namespace cv { namespace dt { namespace sample {

/** Times of a run. The first frame is apart: it builds the OpenCL programs and the buffers. */
struct FrameTimes
{
    int frames = 0;        //!< frames processed
    double firstMs = 0;    //!< compute() of the first frame
    double computeMs = 0;  //!< compute() of the frames after the first, summed
    double loopMs = 0;     //!< the whole loop (read, compute, write) of the frames after the first
};

/** Reads every pair (at most maxFrames when > 0), calls compute(left, right) then
write(index, left) on each. */
FrameTimes runFrames(FrameSource& source, int maxFrames,
                     const std::function<void(const Mat& left, const Mat& right)>& compute,
                     const std::function<void(int index, const Mat& left)>& write);

/** Prints the frame count and, past the first frame, frames per second of compute() and of the
whole loop. */
void printFrameTimes(const FrameTimes& times);

}}}  // namespace cv::dt::sample

#endif
