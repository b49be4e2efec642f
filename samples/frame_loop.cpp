// SPDX-License-Identifier: Apache-2.0
#include "frame_loop.hpp"

#include <opencv2/core/utility.hpp>

#include <cstdio>

namespace cv { namespace dt { namespace sample {

FrameTimes runFrames(FrameSource& source, int maxFrames,
                     const std::function<void(const Mat& left, const Mat& right)>& compute,
                     const std::function<void(int index, const Mat& left)>& write)
{
    FrameTimes times;
    Mat left, right;
    TickMeter loop;
    while (maxFrames <= 0 || times.frames < maxFrames)
    {
        if (times.frames == 1) loop.start();  // from the second frame's read on
        if (!source.read(left, right)) break;
        TickMeter tm;
        tm.start();
        compute(left, right);
        tm.stop();
        write(source.index(), left);
        (times.frames == 0 ? times.firstMs : times.computeMs) += tm.getTimeMilli();
        ++times.frames;
    }
    if (times.frames > 1)
    {
        loop.stop();
        times.loopMs = loop.getTimeMilli();
    }
    if (times.frames == 0) CV_Error(Error::StsError, source.description() + " holds no frame");
    return times;
}

void printFrameTimes(const FrameTimes& t)
{
    std::printf("frames: %d; first frame compute(): %.1f ms (builds the OpenCL programs)\n",
                t.frames, t.firstMs);
    if (t.frames < 2) return;
    const int n = t.frames - 1;
    std::printf(
        "frames 2..%d: compute() %.1f ms/frame = %.2f fps; whole loop (read, compute, write) "
        "%.1f ms/frame = %.2f fps\n",
        t.frames, t.computeMs / n, 1000.0 * n / t.computeMs, t.loopMs / n, 1000.0 * n / t.loopMs);
}

}}}  // namespace cv::dt::sample
