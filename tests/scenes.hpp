// SPDX-License-Identifier: Apache-2.0
// The real stereo pairs bundled in data/ (see data/README.md), read through data/index.json with
// the evaluation tool's loader and scored with its metrics (tools/common), so that the tests and
// docs/results.md count alike.
#ifndef OPENCV_DT_TEST_SCENES_HPP
#define OPENCV_DT_TEST_SCENES_HPP

#include "dataset.hpp"  // tools/common
#include "metrics.hpp"

#include <stdexcept>
#include <string>

namespace dttest {

struct Scene
{
    std::string dataset, name;
    cv::Mat left, right;  // 8UC3 BGR, or 8UC1 for the grayscale scenes (index.json "channels")
    cv::Mat gt;           // CV_32F disparity in pixels, 0 = unknown
    int ndisp = 0;        // search range that covers the GT
};

inline Scene loadScene(const std::string& dataset, const std::string& name)
{
    for (const cv::dt::eval::SceneInfo& info :
         cv::dt::eval::listIndexScenes(std::string(OPENCV_DT_DATA_DIR) + "/index.json"))
    {
        if (info.dataset != dataset || info.scene != name) continue;
        const cv::dt::eval::SceneData d = cv::dt::eval::loadScene(info);
        return Scene{ dataset, name, d.left, d.right, d.gt, info.ndisp };
    }
    throw std::runtime_error("no scene " + dataset + "/" + name + " in index.json");
}

/** Percentage of pixels with GT whose error exceeds `t` pixels (t = 1, 2 or 3); `d1`: KITTI's
D1 instead (error > 3 px and > 5% of the true disparity). `disp` is CV_32F in pixels, every
pixel valid (the matcher fills). */
inline double badPercent(const cv::Mat& disp, const cv::Mat& gt, float t, bool d1 = false)
{
    const cv::dt::eval::ErrorStats s = cv::dt::eval::computeErrorStats(disp, gt);
    if (d1) return s.d1;
    CV_Assert(t == 1.0f || t == 2.0f || t == 3.0f);
    return t == 1.0f ? s.bad1 : t == 2.0f ? s.bad2 : s.bad3;
}

}  // namespace dttest

#endif
