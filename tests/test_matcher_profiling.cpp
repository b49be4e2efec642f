// SPDX-License-Identifier: Apache-2.0
// Profiling and memory accounting of StereoDTMatcher: per-stage device times from OpenCL
// profiling events (getStageDeviceTimes), the kernel timer behind them, and the device memory
// the matcher holds (getDeviceMemoryUsage).
#include "edge_cnn_cases.hpp"
#include "ocl/program.hpp"
#include "stages/stages.hpp"
#include "test_common.hpp"

using namespace cv;
using namespace cv::dt;

namespace {

Ptr<StereoDTMatcher> openclMatcher(int ndisp)
{
    Ptr<StereoDTMatcher> m =
        StereoDTMatcher::create(ndisp, String());       // classical weights: memory without a CNN
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);  // throws without a device: never skips
    return m;
}

size_t memoryAfterCompute(Size size, int ndisp, const std::vector<uchar>& weights = {})
{
    Mat l, r, d;
    dttest::shiftedPair(size, CV_8UC3, 5, 7, l, r);
    Ptr<StereoDTMatcher> m = openclMatcher(ndisp);
    if (!weights.empty()) m->setWeights(weights);
    EXPECT_EQ(m->getDeviceMemoryUsage(), 0u);  // nothing is allocated before compute()
    m->compute(l, r, d);
    return m->getDeviceMemoryUsage();
}

}  // namespace

class MatcherProfiling : public dttest::OclStageTest
{};

TEST_F(MatcherProfiling, KernelTimerCountsTheKernelsItSees)
{
    Mat img = dttest::randomImage(Size(64, 48), CV_8UC1, 3);
    UMat u, bits;
    img.copyTo(u);
    stages::census(u, 7, bits);  // not timed: no timer alive
    cv::dt::ocl::KernelTimer timer;
    EXPECT_EQ(timer.kernels(), 0);
    stages::census(u, 7, bits);
    stages::census(u, 5, bits);
    EXPECT_EQ(timer.kernels(), 2);
    const double ms = timer.take();
    EXPECT_GT(ms, 0.0);
    EXPECT_EQ(timer.take(), 0.0);  // take() restarts
    {
        cv::dt::ocl::KernelTimer inner;  // the innermost timer counts
        stages::census(u, 7, bits);
        EXPECT_EQ(inner.kernels(), 1);
    }
    EXPECT_EQ(timer.kernels(), 2);
    // A timed kernel is complete when launch() returns: its result is the untimed one.
    UMat timed;
    stages::census(u, 7, timed);
    Mat a = bits.getMat(ACCESS_READ), b = timed.getMat(ACCESS_READ);
    EXPECT_EQ(cv::norm(a, b, NORM_INF), 0.0);
}

TEST_F(MatcherProfiling, DeviceTimesPerStageFromProfilingEvents)
{
    Mat l, r;
    dttest::shiftedPair(Size(120, 80), CV_8UC3, 6, 11, l, r);
    Ptr<StereoDTMatcher> m = openclMatcher(24);
    Mat plain, profiled;
    m->compute(l, r, plain);
    EXPECT_TRUE(m->getStageDeviceTimes().empty());  // profiling off
    m->setProfiling(true);
    m->compute(l, r, profiled);
    // Timing each kernel on the profiling queue keeps the order of the stream: same result.
    EXPECT_EQ(cv::norm(plain, profiled, NORM_INF), 0.0);
    const auto host = m->getStageTimes(), dev = m->getStageDeviceTimes();
    ASSERT_EQ(dev.size(), host.size());
    ASSERT_GE(dev.size(), 4u);
    double total = 0;
    for (size_t i = 0; i < dev.size(); ++i)
    {
        EXPECT_EQ(dev[i].first, host[i].first);
        EXPECT_GE(dev[i].second, 0.0) << dev[i].first;
        // The kernels ran inside the stage's host interval (synchronously), so they took less.
        EXPECT_LE(dev[i].second, host[i].second * 1.05 + 0.5) << dev[i].first;
        total += dev[i].second;
    }
    EXPECT_GT(total, 0.0);
    EXPECT_EQ(host.front().first.rfind("left view: ", 0), 0u) << host.front().first;
    // The C++ reference has no device times.
    m->setExecutionMode(StereoDTMatcher::EXEC_REFERENCE);
    m->compute(l, r, profiled);
    EXPECT_FALSE(m->getStageTimes().empty());
    EXPECT_TRUE(m->getStageDeviceTimes().empty());
}

TEST_F(MatcherProfiling, DeviceMemoryGrowsWithSizeAndDisparities)
{
    const Size size(96, 64);
    const size_t m16 = memoryAfterCompute(size, 16), m32 = memoryAfterCompute(size, 32);
    const size_t big = memoryAfterCompute(Size(2 * size.width, 2 * size.height), 16);
    const double cells = double(size.area()) * 16;  // volume cells added by 16 more disparities
    EXPECT_GT(m16, size_t(size.area()) * 3 * 2);    // at least both input images
    // The cost volume (float, or half storage) grows with D; at most a few volumes are held.
    EXPECT_GE(double(m32 - m16), 2.0 * cells) << m16 << " -> " << m32;
    EXPECT_LE(double(m32 - m16), 3 * 4.0 * cells) << m16 << " -> " << m32;
    // Every buffer scales with the area.
    EXPECT_GE(double(big), 3.5 * double(m16)) << m16 << " -> " << big;
    EXPECT_LE(double(big), 4.5 * double(m16)) << m16 << " -> " << big;

    // Learned weights add the network's weights on the device (and nothing per size).
    const dttest::StTensors t = dttest::randomEdgeCnn({ 4, 6 }, { 1, 2 }, 9);
    size_t params = 0;
    for (const auto& kv : t) params += kv.second.values.size();
    const size_t withCnn =
        memoryAfterCompute(size, 16, dttest::safetensorsBytes(t, dttest::edgeCnnMetadata()));
    EXPECT_GE(withCnn, m16 + 4 * params) << m16 << " -> " << withCnn;
    EXPECT_LE(withCnn, m16 + 4 * params + size_t(size.area()) * 16) << m16 << " -> " << withCnn;

    // The C++ reference path holds no device memory.
    Mat l, r, d;
    dttest::shiftedPair(size, CV_8UC3, 5, 7, l, r);
    Ptr<StereoDTMatcher> ref = StereoDTMatcher::create(16);
    ref->setExecutionMode(StereoDTMatcher::EXEC_REFERENCE);
    ref->compute(l, r, d);
    EXPECT_EQ(ref->getDeviceMemoryUsage(), 0u);
}
