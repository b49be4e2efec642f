// SPDX-License-Identifier: Apache-2.0
// Bandwidth rows of opencv_dt_perf, on the device StereoDTMatcher uses (OpenCV's context, or
// the library's own one when OpenCV has no device, as on PoCL):
//   DeviceCopy      UMat::copyTo of a 256 MiB buffer (clEnqueueCopyBuffer): bytes read +
//                   written per second, the bound a bandwidth-limited kernel can reach;
//   DTStage_FusedFloat / DTStage_FusedHalf   cost volume + DT + WTA of both views of a frame
//                   (the fused kernels, stages::costAggregateWta, the device's tuning or
//                   OPENCV_DT_FUSED_TUNING) with the volume stored as float / half;
//   DTStage_Simple  the same with the simple kernels (costVolume, domainTransform, wta).
// bytes_per_second = the bytes the kernels read and write per frame (stages::fusedTraffic /
// simpleTraffic: every volume access counted) / time; "GB/frame" is that count, "of_copy" the
// achieved rate over DeviceCopy's (when DeviceCopy ran first in the same process).
// Inputs: census and classical weights of a synthetic textured pair (the speed of these
// kernels does not depend on the content), built once outside the timing.
#include "perf_bandwidth.hpp"

#include "fused_traffic.hpp"

#include "ocl/device.hpp"
#include "ocl/tuning.hpp"
#include "pipeline.hpp"
#include "stages/fused.hpp"
#include "stages/stages.hpp"

#include <opencv_dt/stereo_dt_matcher.hpp>

#include <benchmark/benchmark.h>

#include <string>
#include <utility>

namespace {

using cv::dt::ocl::Target;
using cv::dt::ocl::TargetScope;
namespace stages = cv::dt::stages;

double copyBytesPerSecond = 0;  // from DeviceCopy, for the "of_copy" counters

const Target& target()
{
    static const Target t = cv::dt::ocl::selectTarget(cv::dt::StereoDTMatcher::EXEC_OPENCL);
    return t;
}

void BM_DeviceCopy(benchmark::State& st, size_t bytes)
{
    TargetScope scope(target());
    cv::UMat a(1, int(bytes), CV_8U, cv::Scalar(1)), b(1, int(bytes), CV_8U);
    a.copyTo(b);  // warm-up: allocation, first touch
    cv::ocl::finish();
    cv::TickMeter tm;
    tm.start();
    for (auto _ : st)
    {
        a.copyTo(b);
        cv::ocl::finish();
    }
    tm.stop();
    st.SetBytesProcessed(int64_t(st.iterations()) * int64_t(2 * bytes));
    copyBytesPerSecond = 2.0 * double(bytes) * double(st.iterations()) / tm.getTimeSec();
    st.SetLabel(cv::ocl::Device::getDefault().name());
}

// One view's inputs on the device.
struct View
{
    cv::UMat left, right, censusLeft, censusRight, wHor, wVert, disp;
    stages::FusedScratch<cv::UMat> scratch;
};

View makeView(const cv::Mat& l, const cv::Mat& r)
{
    View v;
    l.copyTo(v.left);
    r.copyTo(v.right);
    cv::UMat gl, gr;
    stages::grayscale(v.left, gl);
    stages::grayscale(v.right, gr);
    stages::census(gl, 7, v.censusLeft);
    stages::census(gr, 7, v.censusRight);
    stages::edgeWeights(v.left, 60.0f, 60.0f, v.wHor, v.wVert);
    return v;
}

enum StageKind
{
    SIMPLE,
    FUSED_FLOAT,
    FUSED_HALF
};

void BM_DTStage(benchmark::State& st, cv::Size sz, int ndisp, StageKind kind)
{
    TargetScope scope(target());
    cv::Mat big(sz.height, sz.width + ndisp, CV_8UC3);
    cv::RNG(7).fill(big, cv::RNG::UNIFORM, 0, 256);
    const cv::Mat l = big.colRange(ndisp, ndisp + sz.width),
                  r = big.colRange(ndisp / 2, ndisp / 2 + sz.width);
    cv::Mat lf, rf;
    cv::flip(r, lf, 1);
    cv::flip(l, rf, 1);
    View views[2] = { makeView(l, r), makeView(lf, rf) };  // the left view and the mirrored right
    stages::DisparityRange range;
    range.numDisparities = ndisp;
    cv::dt::ocl::FusedTuning tuning =
        cv::dt::ocl::fusedTuning(cv::ocl::Device::getDefault(), ndisp);
    tuning.halfStorage = kind == FUSED_HALF;
    const bool fused = kind != SIMPLE;
    cv::dt::PipelineParams params{};
    params.range = range;
    params.censusWindow = 7;
    params.alpha = 0.43f;
    params.dtIterations = 1;
    params.subpixel = true;
    const stages::FusedPlan plan = stages::fusedPlan(tuning, sz, range);
    auto run = [&] {
        for (View& v : views)
            if (fused)
                stages::costAggregateWta(v.left, v.right, v.censusLeft, v.censusRight, v.wHor,
                                         v.wVert, params, plan, v.scratch, v.disp);
            else
            {
                stages::costVolume(v.left, v.right, v.censusLeft, v.censusRight, 7, range, 0.43f,
                                   v.scratch.volume);
                stages::domainTransform(v.scratch.volume, v.wHor, v.wVert, ndisp, 1);
                stages::wta(v.scratch.volume, sz, range, true, v.disp);
            }
        cv::ocl::finish();
    };
    run();  // warm-up: program builds, buffers
    for (auto _ : st) run();
    const bool columnLocal = plan.columnLocal;
    const stages::Traffic t = fused ? stages::fusedTraffic(sz, 3, ndisp, 1, tuning, columnLocal)
                                    : stages::simpleTraffic(sz, 3, ndisp, 1);
    const double frameBytes = 2 * t.total();
    st.SetBytesProcessed(int64_t(double(st.iterations()) * frameBytes));
    st.counters["GB/frame"] = frameBytes / 1e9;
    if (copyBytesPerSecond > 0)
        st.counters["of_copy"] = benchmark::Counter(frameBytes / copyBytesPerSecond,
                                                    benchmark::Counter::kIsIterationInvariantRate);
    st.SetLabel(fused ? cv::format("vec %d, lwsK %d, %s volume%s", tuning.vec, tuning.lwsK,
                                   tuning.halfStorage ? "half" : "float",
                                   columnLocal ? ", columns in local memory" : "")
                      : std::string("simple kernels, float volume"));
}

}  // namespace

void registerBandwidthBenchmarks(const std::vector<cv::Vec3i>& sizes, bool tiny)
{
    const size_t copyBytes = tiny ? (size_t(1) << 20) : (size_t(256) << 20);
    auto* copy = benchmark::RegisterBenchmark("DeviceCopy", BM_DeviceCopy, copyBytes);
    copy->Unit(benchmark::kMillisecond)->UseRealTime();
    if (tiny) copy->Iterations(1);
    for (const cv::Vec3i& s : sizes)
    {
        const std::string suffix = cv::format("/%dx%d/%d", s[0], s[1], s[2]);
        const std::pair<const char*, StageKind> kinds[] = { { "DTStage_FusedFloat", FUSED_FLOAT },
                                                            { "DTStage_FusedHalf", FUSED_HALF },
                                                            { "DTStage_Simple", SIMPLE } };
        for (const auto& k : kinds)
        {
            auto* b = benchmark::RegisterBenchmark((k.first + suffix).c_str(), BM_DTStage,
                                                   cv::Size(s[0], s[1]), s[2], k.second);
            b->Unit(benchmark::kMillisecond)->UseRealTime();
            if (tiny) b->Iterations(1);
        }
    }
}
