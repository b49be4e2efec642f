// SPDX-License-Identifier: Apache-2.0
// A matcher reused over the frames of a video (one size, unchanged parameters): after the first
// frame, compute() allocates no buffer, on the host or the device, and builds no program. Here
// OpenCV has no device, so the matcher runs in its own context with Mat in and out (the UMat path
// of OpenCV's context: tests/opencv_context).
#include "ocl/program.hpp"
#include "test_common.hpp"
#include "video_checks.hpp"

using namespace cv;
using namespace cv::dt;

TEST(Video, NoAllocationNorBuildAfterTheFirstFrame)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(32);
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    m->setConfidenceEnabled(true);
    const Size size(161, 87);
    Mat l, r, d, conf, right;
    dttest::shiftedPair(size, CV_8UC3, 5, 1, l, r);
    m->compute(l, r, d);  // the first frame allocates and builds
    m->getConfidenceMap(conf);
    m->getRightDisparity(right);
    const size_t memory = m->getDeviceMemoryUsage();
    ASSERT_GT(memory, size_t(0));
    const int programs = dt::ocl::programsBuilt();
    const uint64_t device = dttest::deviceAllocations();
    int host = 0;
    for (int frame = 2; frame <= 4; ++frame)
    {
        dttest::shiftedPair(size, CV_8UC3, 3 + frame, frame, l, r);  // new content, same size
        dttest::CountingAllocator counter;
        m->compute(l, r, d);
        m->getConfidenceMap(conf);
        m->getRightDisparity(right);
        host += counter.count;
        EXPECT_EQ(m->getDeviceMemoryUsage(), memory) << "frame " << frame;
    }
    EXPECT_EQ(host, 0);
    EXPECT_EQ(dttest::deviceAllocations(), device);
    EXPECT_EQ(dt::ocl::programsBuilt(), programs);
    // the counters count: a new size allocates and a new option set builds
    dttest::CountingAllocator counter;
    dttest::shiftedPair(Size(170, 87), CV_8UC3, 5, 9, l, r);
    m->setSubpixel(false);
    m->compute(l, r, d);
    EXPECT_GT(dttest::deviceAllocations(), device);
    EXPECT_GT(dt::ocl::programsBuilt(), programs);
    EXPECT_GT(counter.count, 0);  // the new output
}
