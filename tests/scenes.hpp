// The real stereo pairs bundled in data/ (see data/README.md), read through data/index.json.
#ifndef OPENCV_DT_TEST_SCENES_HPP
#define OPENCV_DT_TEST_SCENES_HPP

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <string>

namespace dttest {

struct Scene
{
    std::string dataset, name;
    cv::Mat left, right;  // 8UC3 BGR
    cv::Mat gt;           // CV_32F disparity in pixels, 0 = unknown
    int ndisp = 0;        // search range that covers the GT
};

inline Scene loadScene(const std::string& dataset, const std::string& name)
{
    const std::string root = std::string(OPENCV_DT_DATA_DIR) + "/";
    std::ifstream f(root + "index.json");
    if (!f) throw std::runtime_error("cannot open " + root + "index.json");
    nlohmann::json index = nlohmann::json::parse(f);
    for (const auto& e : index)
    {
        if (e["dataset"] != dataset || e["scene"] != name) continue;
        Scene s;
        s.dataset = dataset;
        s.name = name;
        s.left = cv::imread(root + e["left"].get<std::string>(), cv::IMREAD_COLOR);
        s.right = cv::imread(root + e["right"].get<std::string>(), cv::IMREAD_COLOR);
        cv::Mat g = cv::imread(root + e["gt"].get<std::string>(), cv::IMREAD_ANYDEPTH);
        if (s.left.empty() || s.right.empty() || g.empty())
            throw std::runtime_error("cannot read scene " + dataset + "/" + name);
        g.convertTo(s.gt, CV_32F, 1.0 / e["gt_scale"].get<double>());
        s.ndisp = e["ndisp_suggested"].get<int>();
        return s;
    }
    throw std::runtime_error("no scene " + dataset + "/" + name + " in index.json");
}

/** Percentage of pixels with GT (> 0) whose error exceeds `t` pixels; `d1` adds KITTI's rule
(error > t and > 5% of the true disparity). `disp` is CV_32F in pixels. */
inline double badPercent(const cv::Mat& disp, const cv::Mat& gt, float t, bool d1 = false)
{
    int bad = 0, n = 0;
    for (int y = 0; y < gt.rows; ++y)
        for (int x = 0; x < gt.cols; ++x)
        {
            const float g = gt.at<float>(y, x);
            if (g <= 0) continue;
            const float e = std::abs(disp.at<float>(y, x) - g);
            ++n;
            bad += e > t && (!d1 || e > 0.05f * g);
        }
    return 100.0 * bad / std::max(n, 1);
}

}  // namespace dttest

#endif
