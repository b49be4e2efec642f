// SPDX-License-Identifier: Apache-2.0
// Random edge-CNN weights for the tests and the benchmarks, which write their own weights files.
#ifndef OPENCV_DT_TEST_EDGE_CNN_CASES_HPP
#define OPENCV_DT_TEST_EDGE_CNN_CASES_HPP

#include "safetensors_writer.hpp"

#include <opencv2/core.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace dttest {

inline StMetadata edgeCnnMetadata()
{
    return { { "format", "opencv_dt.edge_cnn" },
             { "format_version", "1" },
             { "architecture", "test-hed" },
             { "mean", "123.68, 116.78,103.94" },
             { "channel_order", "RGB" },
             { "input_scale", "0.017" },
             { "sigma", "2.5" },
             { "alpha", "0.3" } };
}

inline StTensor randomTensor(cv::RNG& rng, std::vector<int64_t> shape, double stddev,
                             double mean = 0)
{
    StTensor t;
    t.shape = shape;
    size_t n = 1;
    for (int64_t d : shape) n *= size_t(d);
    t.values.resize(n);
    for (float& v : t.values) v = float(mean + rng.gaussian(stddev));
    return t;
}

/** A CV_32F rows x cols matrix of normal values (mean 0), for a layer's weights or a map. */
inline cv::Mat randomWeights(int rows, int cols, uint64_t seed, double stddev)
{
    cv::RNG rng(seed);
    cv::Mat m(rows, cols, CV_32F);
    rng.fill(m, cv::RNG::NORMAL, 0, stddev);
    return m;
}

/** Tensors of a network with `widths[s]` channels and `layers[s]` 3x3 convolutions per stage,
He-initialised so that the activations stay of order one. */
inline StTensors randomEdgeCnn(const std::vector<int>& widths, const std::vector<int>& layers,
                               uint64_t seed)
{
    cv::RNG rng(seed);
    StTensors t;
    int c = 3;
    for (size_t s = 0; s < widths.size(); ++s)
    {
        for (int l = 1; l <= layers[s]; ++l)
        {
            const std::string p = cv::format("stage%d.conv%d.", int(s + 1), l);
            t[p + "weight"] = randomTensor(rng, { widths[s], c, 3, 3 }, std::sqrt(2.0 / (9 * c)));
            t[p + "bias"] = randomTensor(rng, { widths[s] }, 0.1, 0.05);
            c = widths[s];
        }
        const std::string p = cv::format("side%d.", int(s + 1));
        t[p + "weight"] = randomTensor(rng, { 8, c, 1, 1 }, 1.0 / std::sqrt(double(c)));
        t[p + "bias"] = randomTensor(rng, { 8 }, 0.1);
    }
    const int f = 8 * int(widths.size());
    t["fuse.weight"] = randomTensor(rng, { 2, f, 1, 1 }, 1.0 / std::sqrt(double(f)));
    t["fuse.bias"] = randomTensor(rng, { 2 }, 0.1);
    return t;
}

}  // namespace dttest

#endif
