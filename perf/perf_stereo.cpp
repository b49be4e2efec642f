// SPDX-License-Identifier: Apache-2.0
// opencv_dt_perf: whole StereoDTMatcher::compute() (cost volume of both views, DT aggregation,
// WTA, left-right check, fill; the matcher's defaults) for Mat and UMat inputs, with classical
// and learned edge weights, and OpenCV's StereoSGBM MODE_SGBM_3WAY and StereoBM on the same
// images and disparity range.
//
// Learned weights ("_CNN" rows): the file OPENCV_DT_PERF_WEIGHTS names, else a paper-sized
// network (widths 32/64/128/256/256, layers 2/2/3/3/3) with random weights written to a
// temporary file: the speed does not depend on the values.
//
// Input: data/kitti2015/000046_10 (left/right.png), scaled to cover each size and centre-cropped;
// OPENCV_DT_PERF_INPUT=FILE reads the pair from a cv::FileStorage file instead (Mats "left" and
// "right", BGR; tools/device/pack_pair writes one), which needs no opencv_imgcodecs: builds with
// -DOPENCV_DT_PERF_IMGCODECS=OFF read only that (for machines without OpenCV's image libraries,
// tools/device/gpu_bench.sh); OPENCV_DT_PERF_SYNTHETIC=1 (or a missing file) uses synthetic
// textured images instead.
// OPENCV_DT_DATA_DIR overrides the data folder. OPENCV_DT_PERF_TINY=1 registers only small sizes
// with one iteration (CI smoke test `perf.smoke`, not a timing).
// Counters (rates, printed with "/s"): Mpix = width*height/time/1e6, Mpix*disp = width*height*
// numDisparities/time/1e6. DT rows on OpenCL also report, from one more compute() with
// profiling on, the device time per stage in ms (both views summed; OpenCL profiling events,
// see getStageDeviceTimes) as "ms:<stage>", their sum "ms:device", and the device memory the
// matcher holds ("devmem", bytes).
#include <opencv_dt/stereo_dt_matcher.hpp>

#include "edge_cnn_cases.hpp"   // tools/common: random paper-sized weights
#include "opencv_matchers.hpp"  // tools/common
#include "perf_bandwidth.hpp"   // DeviceCopy, DTStage_* rows
#include "perf_cnn.hpp"         // Conv3x3_*, EdgeCnn_* rows

#include <opencv2/calib3d.hpp>
#include <opencv2/core/ocl.hpp>
#if OPENCV_DT_PERF_IMGCODECS
#include <opencv2/imgcodecs.hpp>
#endif
#include <opencv2/imgproc.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

namespace {

bool envOn(const char* name)
{
    const char* v = std::getenv(name);
    return v && *v && std::string(v) != "0";
}

std::string dataDir()
{
    const char* v = std::getenv("OPENCV_DT_DATA_DIR");
    return v && *v ? v : OPENCV_DT_DATA_DIR;
}

// Scale to cover `sz` (keeping the aspect ratio) and centre-crop.
cv::Mat fitTo(const cv::Mat& img, cv::Size sz)
{
    const double s = std::max(double(sz.width) / img.cols, double(sz.height) / img.rows);
    cv::Mat r;
    cv::resize(img, r,
               cv::Size(std::max(sz.width, int(std::ceil(img.cols * s))),
                        std::max(sz.height, int(std::ceil(img.rows * s)))),
               0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    return r(cv::Rect((r.cols - sz.width) / 2, (r.rows - sz.height) / 2, sz.width, sz.height))
        .clone();
}

// Smoothed noise, right view = left shifted by a disparity that varies with the row.
void synthetic(cv::Size sz, int ndisp, cv::Mat& l, cv::Mat& r)
{
    cv::Mat big(sz.height, sz.width + ndisp, CV_8UC3);
    cv::RNG rng(12345);
    rng.fill(big, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(big, big, cv::Size(3, 3), 0.8);
    l.create(sz, CV_8UC3);
    r.create(sz, CV_8UC3);
    for (int y = 0; y < sz.height; ++y)
    {
        const int d = (ndisp / 4) + (y * (ndisp / 2)) / std::max(1, sz.height);
        big.row(y).colRange(ndisp, ndisp + sz.width).copyTo(l.row(y));
        big.row(y).colRange(ndisp - d, ndisp - d + sz.width).copyTo(r.row(y));
    }
}

struct Pair
{
    cv::Mat l, r, lg, rg;  // BGR and gray
};

Pair makePair(cv::Size sz, int ndisp)
{
    static cv::Mat L, R;
    static bool tried = false;
    if (!tried && !envOn("OPENCV_DT_PERF_SYNTHETIC"))
    {
        tried = true;
        const char* input = std::getenv("OPENCV_DT_PERF_INPUT");
        if (input && *input)
        {
            cv::FileStorage fs(input, cv::FileStorage::READ);
            if (fs.isOpened())
            {
                fs["left"] >> L;
                fs["right"] >> R;
            }
            if (L.empty() || R.empty() || L.type() != CV_8UC3 || R.size() != L.size() ||
                R.type() != L.type())
            {
                std::cerr << "opencv_dt_perf: OPENCV_DT_PERF_INPUT '" << input
                          << "' holds no 8-bit BGR pair 'left', 'right' of one size\n";
                std::exit(2);
            }
        }
#if OPENCV_DT_PERF_IMGCODECS
        else
        {
            L = cv::imread(dataDir() + "/kitti2015/000046_10/left.png", cv::IMREAD_COLOR);
            R = cv::imread(dataDir() + "/kitti2015/000046_10/right.png", cv::IMREAD_COLOR);
        }
#endif
        if (L.empty() || R.empty())
            std::cerr << "opencv_dt_perf: KITTI pair not found under " << dataDir()
                      << " (or built without imgcodecs and no OPENCV_DT_PERF_INPUT), using "
                         "synthetic images\n";
    }
    Pair p;
    if (!L.empty() && !R.empty())
    {
        p.l = fitTo(L, sz);
        p.r = fitTo(R, sz);
    }
    else
        synthetic(sz, ndisp, p.l, p.r);
    cv::cvtColor(p.l, p.lg, cv::COLOR_BGR2GRAY);
    cv::cvtColor(p.r, p.rg, cv::COLOR_BGR2GRAY);
    return p;
}

// "OpenCL (own context): <device>" -> "OpenCL (own context)"; the full string is in the context.
std::string shortDevice(const std::string& info)
{
    return info.substr(0, info.find(':'));
}

// Counters are rates: "Mpix" reads Mpix/s, "Mpix*disp" reads Mpix*disparities/s.
void setCounters(benchmark::State& st, cv::Size sz, int ndisp)
{
    const double mpix = sz.area() / 1e6;
    st.counters["Mpix"] = benchmark::Counter(mpix, benchmark::Counter::kIsIterationInvariantRate);
    st.counters["Mpix*disp"] =
        benchmark::Counter(mpix * ndisp, benchmark::Counter::kIsIterationInvariantRate);
}

// The learned model of the "_CNN" rows (see the top of the file), written once.
const std::string& learnedWeights()
{
    static const std::string path = [] {
        const char* env = std::getenv("OPENCV_DT_PERF_WEIGHTS");
        if (env && *env) return std::string(env);
        const std::string tmp = cv::tempfile("_perf_edge_cnn.safetensors");
        dttest::StMetadata md = dttest::edgeCnnMetadata();
        md["architecture"] = "random paper-sized (perf)";
        dttest::writeSafetensors(
            tmp, dttest::randomEdgeCnn({ 32, 64, 128, 256, 256 }, { 2, 2, 3, 3, 3 }, 7), md);
        std::atexit([] { std::remove(learnedWeights().c_str()); });
        return tmp;
    }();
    return path;
}

// "left view: domain transform" -> "dt": short counter names, both views summed.
std::string stageKey(std::string name)
{
    for (const char* view : { "left view: ", "right view: " })
        if (name.rfind(view, 0) == 0) name = name.substr(std::strlen(view));
    const std::pair<const char*, const char*> keys[] = {
        { "fused", "cost+dt+wta" },  { "census + cost", "census+cost" }, { "census", "census" },
        { "edge weights", "edges" }, { "domain transform", "dt" },       { "winner", "wta" },
        { "left-right", "lr+fill" }, { "weighted median", "wmf" },       { "median", "median" }
    };
    for (const auto& k : keys)
        if (name.find(k.first) != std::string::npos) return k.second;
    return name;
}

// One profiled compute() after the timed ones: device time per stage, and memory held.
template <class A>
void deviceCounters(benchmark::State& st, cv::dt::StereoDTMatcher& m, const A& l, const A& r,
                    A& disp)
{
    st.counters["devmem"] =
        benchmark::Counter(double(m.getDeviceMemoryUsage()), benchmark::Counter::kDefaults,
                           benchmark::Counter::kIs1024);
    m.setProfiling(true);
    m.compute(l, r, disp);
    m.setProfiling(false);
    double total = 0;
    for (const auto& t : m.getStageDeviceTimes())
    {
        st.counters["ms:" + stageKey(t.first)].value += t.second;
        total += t.second;
    }
    if (total > 0) st.counters["ms:device"] = total;
}

cv::Ptr<cv::dt::StereoDTMatcher> dtMatcher(int ndisp, bool learned, bool fillSmoothing = true,
                                           double smoothingConfidence = 0.0)
{
    cv::Ptr<cv::dt::StereoDTMatcher> m = cv::dt::StereoDTMatcher::create(ndisp);
    m->setWeights(learned ? learnedWeights() : std::string());  // "": the classical weights
    m->setFillSmoothing(fillSmoothing);
    m->setFillSmoothingConfidence(smoothingConfidence);
    return m;
}

// `fillSmoothing` false: the "_NoFillSmoothing" row, DT_Mat without the fill's weighted median,
// whose ratio to DT_Mat is that step's cost; `smoothingConfidence` > 0: the
// "_SmoothLowConfidence" row, the median also on the pixels below that peak ratio.
void BM_DT_Mat(benchmark::State& st, cv::Size sz, int ndisp, bool learned, bool fillSmoothing,
               double smoothingConfidence)
{
    const Pair p = makePair(sz, ndisp);
    cv::Ptr<cv::dt::StereoDTMatcher> m =
        dtMatcher(ndisp, learned, fillSmoothing, smoothingConfidence);
    cv::Mat disp;
    m->compute(p.l, p.r, disp);  // warm-up: program build, buffers
    for (auto _ : st)
    {
        m->compute(p.l, p.r, disp);
        benchmark::DoNotOptimize(disp.data);
    }
    setCounters(st, sz, ndisp);
    deviceCounters(st, *m, p.l, p.r, disp);
    st.SetLabel(shortDevice(m->getDeviceInfo()));
}

void BM_DT_UMat(benchmark::State& st, cv::Size sz, int ndisp, bool learned)
{
    const Pair p = makePair(sz, ndisp);
    cv::UMat l, r, disp;
    p.l.copyTo(l);
    p.r.copyTo(r);
    cv::Ptr<cv::dt::StereoDTMatcher> m = dtMatcher(ndisp, learned);
    m->compute(l, r, disp);
    for (auto _ : st)
    {
        m->compute(l, r, disp);
        // Wait for the result: mapping the output synchronizes OpenCV's queue.
        cv::Mat h = disp.getMat(cv::ACCESS_READ);
        benchmark::DoNotOptimize(h.data);
    }
    setCounters(st, sz, ndisp);
    deviceCounters(st, *m, l, r, disp);
    st.SetLabel(shortDevice(m->getDeviceInfo()));
}

// One of OpenCV's matchers on Mats: a warm-up call, then the timed loop.
void timeOpenCV(benchmark::State& st, cv::StereoMatcher& m, const cv::Mat& l, const cv::Mat& r,
                cv::Size sz, int ndisp)
{
    cv::Mat disp;
    m.compute(l, r, disp);
    for (auto _ : st)
    {
        m.compute(l, r, disp);
        benchmark::DoNotOptimize(disp.data);
    }
    setCounters(st, sz, ndisp);
    st.SetLabel("OpenCV CPU, " + std::to_string(cv::getNumThreads()) + " threads");
}

// The evaluation tool's parameters (tools/common/opencv_matchers.hpp).
void BM_SGBM3Way(benchmark::State& st, cv::Size sz, int ndisp)
{
    const Pair p = makePair(sz, ndisp);
    timeOpenCV(st, *cv::dt::eval::createSGBM(cv::StereoSGBM::MODE_SGBM_3WAY, ndisp, p.l.channels()),
               p.l, p.r, sz, ndisp);
}

// The evaluation tool's parameters (tools/common/opencv_matchers.hpp), grayscale Mat input (CPU path).
void BM_StereoBM(benchmark::State& st, cv::Size sz, int ndisp)
{
    const Pair p = makePair(sz, ndisp);
    timeOpenCV(st, *cv::dt::eval::createBM(ndisp), p.lg, p.rg, sz, ndisp);
}

// ---- video: 100 frames of one size per iteration ----
// kDistinct frames (the pair widened by their count and cropped one column further each time:
// new content, one size), cycled to kFrames computes. "fps" = frames per second.
const int kFrames = 100, kDistinct = 10;

std::vector<Pair> videoFrames(cv::Size sz, int ndisp)
{
    const Pair wide = makePair(cv::Size(sz.width + kDistinct, sz.height), ndisp);
    std::vector<Pair> f(kDistinct);
    for (int i = 0; i < kDistinct; ++i)
    {
        const cv::Rect crop(i, 0, sz.width, sz.height);
        f[i].l = wide.l(crop).clone();
        f[i].r = wide.r(crop).clone();
    }
    return f;
}

void setFps(benchmark::State& st)
{
    st.counters["fps"] = benchmark::Counter(kFrames, benchmark::Counter::kIsIterationInvariantRate);
}

// DT on UMats already on the device. Synchronous: each frame's output is read (waited for) before
// the next frame is enqueued. Pipelined: frame n + 1 is enqueued before frame n's output is read
// (two outputs in turn), so that the host's work on a frame overlaps the device's on the previous
// one; this needs OpenCV's context (OPENCV_OPENCL_DEVICE=:CPU: for PoCL), elsewhere compute()
// itself waits and both rows time the same thing.
void BM_Video_DT(benchmark::State& st, cv::Size sz, int ndisp, bool pipelined)
{
    const std::vector<Pair> f = videoFrames(sz, ndisp);
    std::vector<cv::UMat> l(f.size()), r(f.size()), out(2);
    for (size_t i = 0; i < f.size(); ++i)
    {
        f[i].l.copyTo(l[i]);
        f[i].r.copyTo(r[i]);
    }
    cv::Ptr<cv::dt::StereoDTMatcher> m = dtMatcher(ndisp, false);
    m->compute(l[0], r[0], out[0]);  // warm-up: program build, buffers
    m->compute(l[0], r[0], out[1]);
    for (auto _ : st)
        for (int n = 0; n < kFrames; ++n)
        {
            m->compute(l[n % kDistinct], r[n % kDistinct], out[n % 2]);
            if (pipelined && n == 0) continue;
            const cv::Mat h = out[(pipelined ? n - 1 : n) % 2].getMat(cv::ACCESS_READ);
            benchmark::DoNotOptimize(h.data);
            if (pipelined && n == kFrames - 1)
                benchmark::DoNotOptimize(out[n % 2].getMat(cv::ACCESS_READ).data);
        }
    setFps(st);
    st.SetLabel(shortDevice(m->getDeviceInfo()));
}

void BM_Video_SGBM3Way(benchmark::State& st, cv::Size sz, int ndisp)
{
    const std::vector<Pair> f = videoFrames(sz, ndisp);
    cv::Ptr<cv::StereoMatcher> m =
        cv::dt::eval::createSGBM(cv::StereoSGBM::MODE_SGBM_3WAY, ndisp, 3);
    cv::Mat disp;
    m->compute(f[0].l, f[0].r, disp);
    for (auto _ : st)
        for (int n = 0; n < kFrames; ++n)
        {
            m->compute(f[n % kDistinct].l, f[n % kDistinct].r, disp);
            benchmark::DoNotOptimize(disp.data);
        }
    setFps(st);
    st.SetLabel("OpenCV CPU, " + std::to_string(cv::getNumThreads()) + " threads");
}

struct Case
{
    int w, h, ndisp;
};

}  // namespace

int main(int argc, char** argv)
{
    const bool tiny = envOn("OPENCV_DT_PERF_TINY");
    const std::vector<Case> cases = tiny ? std::vector<Case>{ { 160, 96, 16 }, { 128, 64, 32 } }
                                         : std::vector<Case>{ { 1242, 375, 128 },
                                                              { 1242, 375, 256 },
                                                              { 640, 480, 64 },
                                                              { 1920, 1080, 256 } };
    for (const Case& c : cases)
    {
        const cv::Size sz(c.w, c.h);
        const std::string suffix =
            "/" + std::to_string(c.w) + "x" + std::to_string(c.h) + "/" + std::to_string(c.ndisp);
        std::vector<benchmark::internal::Benchmark*> b = {
            benchmark::RegisterBenchmark(("DT_UMat" + suffix).c_str(), BM_DT_UMat, sz, c.ndisp,
                                         false),
            benchmark::RegisterBenchmark(("DT_Mat" + suffix).c_str(), BM_DT_Mat, sz, c.ndisp, false,
                                         true, 0.0)
        };
        if (&c == &cases.front())  // the weighted median's cost, at KITTI's size (issue #20)
        {
            b.push_back(benchmark::RegisterBenchmark(("DT_Mat_NoFillSmoothing" + suffix).c_str(),
                                                     BM_DT_Mat, sz, c.ndisp, false, false, 0.0));
            b.push_back(
                benchmark::RegisterBenchmark(("DT_Mat_SmoothLowConfidence" + suffix).c_str(),
                                             BM_DT_Mat, sz, c.ndisp, false, true, 0.1));
        }
        if (!tiny || &c == &cases.front())  // the smoke run: the CNN at one size is enough
        {
            b.push_back(benchmark::RegisterBenchmark(("DT_UMat_CNN" + suffix).c_str(), BM_DT_UMat,
                                                     sz, c.ndisp, true));
            b.push_back(benchmark::RegisterBenchmark(("DT_Mat_CNN" + suffix).c_str(), BM_DT_Mat, sz,
                                                     c.ndisp, true, true, 0.0));
        }
        b.push_back(
            benchmark::RegisterBenchmark(("SGBM3Way" + suffix).c_str(), BM_SGBM3Way, sz, c.ndisp));
        b.push_back(
            benchmark::RegisterBenchmark(("StereoBM" + suffix).c_str(), BM_StereoBM, sz, c.ndisp));
        for (auto* x : b)
        {
            x->Unit(benchmark::kMillisecond)->UseRealTime();
            if (tiny) x->Iterations(1);
        }
    }
    {
        const Case& c = cases.front();  // 1242x375/128 (smoke run: the first tiny case)
        const cv::Size sz(c.w, c.h);
        const std::string suffix = "/" + std::to_string(c.w) + "x" + std::to_string(c.h) + "/" +
                                   std::to_string(c.ndisp) + "/" + std::to_string(kFrames) +
                                   "frames";
        benchmark::internal::Benchmark* v[3] = {
            benchmark::RegisterBenchmark(("Video_DT_UMat_sync" + suffix).c_str(), BM_Video_DT, sz,
                                         c.ndisp, false),
            benchmark::RegisterBenchmark(("Video_DT_UMat_pipelined" + suffix).c_str(), BM_Video_DT,
                                         sz, c.ndisp, true),
            benchmark::RegisterBenchmark(("Video_SGBM3Way" + suffix).c_str(), BM_Video_SGBM3Way, sz,
                                         c.ndisp)
        };
        for (auto* x : v)
        {
            x->Unit(benchmark::kMillisecond)->UseRealTime();
            if (tiny) x->Iterations(1);
        }
    }
    {
        std::vector<cv::Vec3i> sizes;
        for (const Case& c : cases)
            if (tiny || c.ndisp == 128 || c.w == 640) sizes.emplace_back(c.w, c.h, c.ndisp);
        registerBandwidthBenchmarks(sizes, tiny);
    }
    registerCnnBenchmarks(learnedWeights(), tiny);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    {
        cv::Ptr<cv::dt::StereoDTMatcher> m = cv::dt::StereoDTMatcher::create();
        benchmark::AddCustomContext("opencv_dt.device", m->getDeviceInfo());
        benchmark::AddCustomContext("opencv.version", CV_VERSION);
        benchmark::AddCustomContext("opencv.threads", std::to_string(cv::getNumThreads()));
        benchmark::AddCustomContext(
            "opencv.ocl", cv::ocl::useOpenCL() ? cv::ocl::Device::getDefault().name() : "off");
        benchmark::AddCustomContext("input", envOn("OPENCV_DT_PERF_SYNTHETIC") ? "synthetic"
                                             : std::getenv("OPENCV_DT_PERF_INPUT")
                                                 ? std::getenv("OPENCV_DT_PERF_INPUT")
                                                 : "kitti2015/000046_10 (scaled+cropped)");
        m->setWeights(learnedWeights());
        benchmark::AddCustomContext("opencv_dt.learned_weights", m->getWeightsInfo());
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
