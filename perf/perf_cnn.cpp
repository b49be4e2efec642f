// SPDX-License-Identifier: Apache-2.0
// Edge-CNN benchmarks: where the learned weights' time goes, and what the per-device choice of
// the 3x3 convolution kernel (conv3x3Plan, src/stages/edge_cnn_layers.cpp) is worth.
#include "perf_cnn.hpp"

#include "ocl/device.hpp"
#include "stages/edge_cnn.hpp"

#include <opencv_dt/stereo_dt_matcher.hpp>

#include <opencv2/core/ocl.hpp>

#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

namespace {

using cv::dt::cnn::CONV3X3_TILED;
using cv::dt::cnn::CONV3X3_VECTOR;

struct ConvLayer
{
    int w, h, cin, cout;
};

// The paper network's 3x3 convolutions (widths 32/64/128/256/256, layers 2/2/3/3/3) on the
// half-resolution input of a `w` x `h` view.
std::vector<ConvLayer> paperLayers(int w, int h)
{
    std::vector<ConvLayer> l;
    const int widths[] = { 32, 64, 128, 256, 256 }, layers[] = { 2, 2, 3, 3, 3 };
    int cw = (w + 1) / 2, ch = (h + 1) / 2, c = 3;
    for (int s = 0; s < 5; ++s)
    {
        if (s > 0) cw /= 2, ch /= 2;
        for (int i = 0; i < layers[s]; ++i)
        {
            l.push_back({ cw, ch, c, widths[s] });
            c = widths[s];
        }
    }
    return l;
}

// The matcher's OpenCL device made current while the result lives (device), or nothing; `label`:
// "OpenCL (own context)" or the like, or "C++ (Eigen)".
std::unique_ptr<cv::dt::ocl::TargetScope> deviceScope(bool device, std::string& label)
{
    if (!device)
    {
        label = "C++ (Eigen)";
        return nullptr;
    }
    const cv::dt::ocl::Target t = cv::dt::ocl::selectTarget(cv::dt::StereoDTMatcher::EXEC_OPENCL);
    label = t.info.substr(0, t.info.find(':'));
    return std::unique_ptr<cv::dt::ocl::TargetScope>(new cv::dt::ocl::TargetScope(t));
}

// Inputs and weights of every layer, on the host and on the device.
struct ConvData
{
    std::vector<cv::Mat> in, w, b;
    std::vector<cv::UMat> uin, uw, ub;
    double flops = 0;  // multiply + add per output and tap
};

ConvData convData(const std::vector<ConvLayer>& layers, bool device)
{
    ConvData d;
    cv::RNG rng(5);
    for (const ConvLayer& l : layers)
    {
        d.in.emplace_back(l.cin * l.h, l.w, CV_32F);
        d.w.emplace_back(l.cout, l.cin * 9, CV_32F);
        d.b.emplace_back(1, l.cout, CV_32F);
        rng.fill(d.in.back(), cv::RNG::UNIFORM, -1, 1);
        rng.fill(d.w.back(), cv::RNG::NORMAL, 0, 0.1);
        rng.fill(d.b.back(), cv::RNG::NORMAL, 0, 0.1);
        if (device)
        {
            d.uin.emplace_back(d.in.back().getUMat(cv::ACCESS_READ).clone());
            d.uw.emplace_back(d.w.back().getUMat(cv::ACCESS_READ).clone());
            d.ub.emplace_back(d.b.back().getUMat(cv::ACCESS_READ).clone());
        }
        d.flops += 2.0 * l.w * l.h * l.cout * l.cin * 9;
    }
    return d;
}

// kernel: CONV3X3_TILED or CONV3X3_VECTOR on the matcher's OpenCL device; -1: the C++ reference.
void BM_Conv3x3(benchmark::State& st, int w, int h, int kernel)
{
    const std::vector<ConvLayer> layers = paperLayers(w, h);
    const bool device = kernel >= 0;
    std::string label;
    const std::unique_ptr<cv::dt::ocl::TargetScope> scope = deviceScope(device, label);
    ConvData d = convData(layers, device);
    cv::Mat out;
    cv::UMat uout;
    auto run = [&] {
        for (size_t i = 0; i < layers.size(); ++i)
        {
            if (device)
                cv::dt::cnn::conv3x3Relu(d.uin[i], layers[i].cin, d.uw[i], d.ub[i], uout, kernel);
            else
                cv::dt::cnn::conv3x3Relu(d.in[i], layers[i].cin, d.w[i], d.b[i], out);
        }
        if (device) cv::ocl::finish();
    };
    run();  // warm-up: program build
    for (auto _ : st) run();
    st.counters["GFLOP"] =
        benchmark::Counter(d.flops / 1e9, benchmark::Counter::kIsIterationInvariantRate);
    st.SetLabel(label);
}

// The whole network on one image of w x h (both paths); `pair`: on two such images, both
// views of a frame (EdgeCnn::edgeWeightsPair, one batch of two on the device).
void BM_EdgeCnn(benchmark::State& st, const std::string& weights, int w, int h, bool device,
                bool pair)
{
    const std::shared_ptr<const cv::dt::EdgeCnn> net = cv::dt::EdgeCnn::load(weights);
    cv::Mat img(h, w, CV_8UC3);
    cv::RNG(9).fill(img, cv::RNG::UNIFORM, 0, 256);  // the speed does not depend on the content
    std::string label;
    const std::unique_ptr<cv::dt::ocl::TargetScope> scope = deviceScope(device, label);
    cv::Mat wh, wv, wh2, wv2, img2;
    cv::flip(img, img2, 1);  // the right view's image is a mirrored one
    cv::UMat uimg, uimg2, uwh, uwv, uwh2, uwv2;
    img.copyTo(uimg);
    img2.copyTo(uimg2);
    auto run = [&] {
        if (device)
        {
            if (pair)
                net->edgeWeightsPair(uimg, uimg2, uwh, uwv, uwh2, uwv2);
            else
                net->edgeWeights(uimg, uwh, uwv);
            cv::ocl::finish();
        }
        else if (pair)
            net->edgeWeightsPair(img, img2, wh, wv, wh2, wv2);
        else
            net->edgeWeights(img, wh, wv);
    };
    run();
    for (auto _ : st) run();
    st.counters["Mpix"] = benchmark::Counter((pair ? 2 : 1) * w * h / 1e6,
                                             benchmark::Counter::kIsIterationInvariantRate);
    st.SetLabel(label);
}

}  // namespace

void registerCnnBenchmarks(const std::string& weights, bool tiny)
{
    const int w = tiny ? 64 : 640, h = tiny ? 48 : 480;
    const std::string size = "/" + std::to_string(w) + "x" + std::to_string(h);
    const std::string stacked = "/" + std::to_string(w) + "x" + std::to_string(2 * h);
    benchmark::internal::Benchmark* b[] = {
        benchmark::RegisterBenchmark(("Conv3x3_Tiled" + size).c_str(), BM_Conv3x3, w, h,
                                     int(CONV3X3_TILED)),
        benchmark::RegisterBenchmark(("Conv3x3_Vector" + size).c_str(), BM_Conv3x3, w, h,
                                     int(CONV3X3_VECTOR)),
        benchmark::RegisterBenchmark(("Conv3x3_Cpp" + size).c_str(), BM_Conv3x3, w, h, -1),
        benchmark::RegisterBenchmark(("EdgeCnn_UMat" + size).c_str(), BM_EdgeCnn, weights, w, h,
                                     true, false),
        benchmark::RegisterBenchmark(("EdgeCnn_Mat" + size).c_str(), BM_EdgeCnn, weights, w, h,
                                     false, false),
        benchmark::RegisterBenchmark(("EdgeCnn_UMat" + stacked).c_str(), BM_EdgeCnn, weights, w,
                                     2 * h, true, false),
        benchmark::RegisterBenchmark(("EdgeCnn_UMat_Pair" + size).c_str(), BM_EdgeCnn, weights, w,
                                     h, true, true)
    };
    for (auto* x : b)
    {
        x->Unit(benchmark::kMillisecond)->UseRealTime();
        if (tiny) x->Iterations(1);
    }
}
