// SPDX-License-Identifier: Apache-2.0
// opencv_dt_pack_pair LEFT RIGHT OUT: writes a stereo pair as one cv::FileStorage file (Mats
// "left" and "right", 8-bit BGR; OUT's extension picks the format, e.g. .yml.gz), which
// opencv_dt_perf reads with OPENCV_DT_PERF_INPUT without opencv_imgcodecs: for machines that
// have none of OpenCV's image libraries (gpu_bench.sh).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <iostream>

int main(int argc, char** argv)
{
    if (argc != 4)
    {
        std::cerr << "usage: opencv_dt_pack_pair LEFT RIGHT OUT.yml.gz\n";
        return 2;
    }
    const cv::Mat left = cv::imread(argv[1], cv::IMREAD_COLOR),
                  right = cv::imread(argv[2], cv::IMREAD_COLOR);
    if (left.empty() || right.empty() || left.size() != right.size())
    {
        std::cerr << "opencv_dt_pack_pair: cannot read two images of one size from '" << argv[1]
                  << "' and '" << argv[2] << "'\n";
        return 1;
    }
    cv::FileStorage fs(argv[3], cv::FileStorage::WRITE);
    if (!fs.isOpened())
    {
        std::cerr << "opencv_dt_pack_pair: cannot write '" << argv[3] << "'\n";
        return 1;
    }
    fs << "left" << left << "right" << right;
    std::cout << argv[3] << ": " << left.cols << "x" << left.rows << " pair\n";
    return 0;
}
