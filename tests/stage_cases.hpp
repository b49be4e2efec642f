// SPDX-License-Identifier: Apache-2.0
// The awkward sizes and disparity ranges every stage test runs over.
#ifndef OPENCV_DT_STAGE_CASES_HPP
#define OPENCV_DT_STAGE_CASES_HPP

#include <opencv2/core.hpp>

#include <ostream>
#include <vector>

namespace dttest {

struct StageCase
{
    cv::Size size;
    int minDisparity;
    int numDisparities;
    int channels;
    bool roi;  // inputs are views with an offset into a larger image
};

inline std::ostream& operator<<(std::ostream& os, const StageCase& c)
{
    return os << c.size.width << "x" << c.size.height << " d[" << c.minDisparity << ","
              << c.minDisparity + c.numDisparities - 1 << "] cn" << c.channels
              << (c.roi ? " roi" : "");
}

inline std::vector<StageCase> stageCases()
{
    return {
        { { 37, 23 }, 0, 1, 3, false },   { { 37, 23 }, 0, 7, 1, true },
        { { 37, 23 }, -3, 7, 3, true },   { { 38, 21 }, 5, 30, 3, false },
        { { 631, 479 }, 0, 64, 3, true }, { { 631, 479 }, -20, 200, 1, false },
    };
}

/** An image of the case's size, possibly a view into a larger one. */
inline cv::Mat caseImage(const StageCase& c, uint64_t seed, cv::Mat& storage)
{
    cv::RNG rng(seed);
    const int type = CV_8UC(c.channels);
    storage.create(c.size.height + (c.roi ? 9 : 0), c.size.width + (c.roi ? 13 : 0), type);
    rng.fill(storage, cv::RNG::UNIFORM, 0, 256);
    return c.roi ? storage(cv::Rect(7, 5, c.size.width, c.size.height)) : storage;
}

}  // namespace dttest

#endif
