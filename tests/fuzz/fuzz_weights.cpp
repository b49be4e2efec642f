// SPDX-License-Identifier: Apache-2.0
// libFuzzer target of the weights loader (tests/fuzz/README.md): any bytes either load or give a
// cv::Exception; a file that loads gives edge weights in [0, 1] on a small image (host path),
// the loader's promise that it refuses what cannot be computed finitely.
#include "stages/edge_cnn.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    std::shared_ptr<const cv::dt::EdgeCnn> net;
    try
    {
        net = cv::dt::EdgeCnn::loadFromMemory(std::vector<uchar>(data, data + size), "fuzz");
    }
    catch (const cv::Exception&)
    {
        return 0;  // refused with a message: the expected outcome for almost every input
    }
    // Small networks only: a valid file may hold thousands of channels, too slow to run per input
    // (800 kB hold at most 400k parameters, F16 being the smallest dtype).
    if (size > 800000) return 0;
    static const cv::Mat img = [] {
        cv::Mat m(32, 33, CV_8UC3);
        cv::RNG(7).fill(m, cv::RNG::UNIFORM, 0, 256);
        return m;
    }();
    cv::Mat wHor, wVert;
    net->edgeWeights(img, wHor, wVert);
    for (const cv::Mat& w : { wHor, wVert })
        if (!cv::checkRange(w, true, nullptr, 0.0, 1.0 + 1e-6))
        {
            std::fprintf(stderr, "fuzz_weights: a loaded file gave edge weights outside [0, 1]\n");
            std::abort();
        }
    return 0;
}
