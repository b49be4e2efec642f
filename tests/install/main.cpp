// SPDX-License-Identifier: Apache-2.0
// A program built against the *installed* opencv_dt (find_package + opencv_dt::opencv_dt).
#include <opencv_dt/opencv_dt.hpp>

#include <iostream>

int main()
{
    cv::Mat big(40, 90, CV_8UC3);
    cv::randu(big, 0, 255);
    cv::Mat l = big.colRange(0, 80).clone(), r = big.colRange(4, 84).clone(), d;
    cv::Ptr<cv::dt::StereoDTMatcher> m = cv::dt::StereoDTMatcher::create(16);
    m->compute(l, r, d);
    const int expected = 4 * 16;
    const int good = cv::countNonZero(cv::abs(d.colRange(8, 70) - expected) <= 4);
    std::cout << m->getDeviceInfo() << ": " << good << " of " << 62 * 40
              << " pixels at disparity 4\n";
    return good > 0.95 * 62 * 40 ? 0 : 1;
}
