// SPDX-License-Identifier: Apache-2.0
#include "disparity_io.hpp"

#include "metrics.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <fstream>
#include <vector>

namespace cv { namespace dt { namespace eval {

namespace {

uint32_t byteSwapped(uint32_t u)
{
    return (u >> 24) | ((u >> 8) & 0xff00u) | ((u << 8) & 0xff0000u) | (u << 24);
}

}  // namespace

Mat readPFM(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) CV_Error(Error::StsError, "cannot open " + path);
    std::string magic;
    long long w = 0, h = 0;
    double scale = 0;
    f >> magic >> w >> h >> scale;
    f.get();  // the single whitespace after the scale
    if (!f || (magic != "Pf" && magic != "PF") || w <= 0 || h <= 0 || w > 1 << 20 || h > 1 << 20 ||
        scale == 0)
        CV_Error(Error::StsError, "not a PFM file (expected Pf/PF, width, height, a non-zero "
                                  "scale): " +
                                      path);
    const int cn = magic == "PF" ? 3 : 1;
    std::vector<float> buf(size_t(w) * size_t(h) * cn);
    f.read(reinterpret_cast<char*>(buf.data()), std::streamsize(buf.size() * sizeof(float)));
    if (!f) CV_Error(Error::StsError, "truncated PFM file: " + path);
    const bool bigEndian = scale > 0;  // only the sign counts
    Mat out(int(h), int(w), CV_32FC1);
    for (int y = 0; y < out.rows; ++y)
        for (int x = 0; x < out.cols; ++x)
        {
            float v = buf[(size_t(h - 1 - y) * size_t(w) + size_t(x)) * cn];  // rows bottom-up
            if (bigEndian)
            {
                uint32_t u;
                std::memcpy(&u, &v, 4);
                u = byteSwapped(u);
                std::memcpy(&v, &u, 4);
            }
            out.at<float>(y, x) = v;
        }
    return out;
}

void writePFM(const std::string& path, const Mat& map)
{
    CV_Assert(map.type() == CV_32FC1);
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << "Pf\n" << map.cols << " " << map.rows << "\n-1\n";
    for (int y = map.rows - 1; y >= 0; --y)
        f.write(reinterpret_cast<const char*>(map.ptr<float>(y)),
                std::streamsize(map.cols * sizeof(float)));
    if (!f) CV_Error(Error::StsError, "cannot write " + path);
}

Mat readDisparityGT(const std::string& path, const std::string& format, double scale)
{
    if (!(scale > 0))
        CV_Error(Error::StsBadArg,
                 cv::format("ground truth %s: scale %g; expected > 0", path.c_str(), scale));
    Mat gt;
    if (format == "pfm")
        gt = readPFM(path);
    else
    {
        Mat raw = imread(path, IMREAD_UNCHANGED);
        if (raw.empty()) CV_Error(Error::StsError, "cannot read " + path);
        if (raw.channels() > 1) extractChannel(raw, raw, 0);
        raw.convertTo(gt, CV_32F);
    }
    if (scale != 1.0) gt.convertTo(gt, CV_32F, 1.0 / scale);  // inf / NaN stay non-finite
    if (countNonZero(gtMask(gt)) == 0)
        CV_Error(Error::StsError, "the ground truth " + path +
                                      " has no pixel with a disparity "
                                      "(finite and > 0): nothing to evaluate");
    return gt;
}

std::string gtFormatOf(const std::string& path)
{
    const std::string ext = ".pfm";
    const bool pfm =
        path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
    return pfm ? "pfm" : "png";
}

}}}  // namespace cv::dt::eval
