// stereo_dt_match: disparity of a rectified pair with cv::dt::StereoDTMatcher, in the style of
// OpenCV's samples/cpp/stereo_match.cpp.
//
//   stereo_dt_match LEFT RIGHT [--max-disparity=N] [--min-disparity=N]
//                   [--disparity=OUT.pfm|OUT.png] [--color=OUT.png] [--gt=GT --gt-scale=S]
//                   [--no-lr] [--cpu] [--weights=MODEL.safetensors]
#include <opencv_dt/opencv_dt.hpp>

#include "cli.hpp"
#include "disparity_io.hpp"
#include "metrics.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <iostream>

using namespace cv;

namespace {

const char* const kKeys =
    "{@left         |       | left image (reference)}"
    "{@right        |       | right image}"
    "{max-disparity | 128   | number of disparities searched (numDisparities, as in OpenCV's stereo_match)}"
    "{min-disparity | 0     | smallest disparity searched}"
    "{disparity     |       | write the disparity: .pfm (float pixels) or .png (16-bit, disparity*256, 0 = invalid)}"
    "{color         |       | write a colourized disparity map (.png)}"
    "{gt            |       | ground-truth disparity (PNG/PGM/PFM) to evaluate against}"
    "{gt-scale      | 1     | divide the ground truth's stored values by this (e.g. 256 for KITTI, 4 for teddy)}"
    "{no-lr         |       | no left-right check and fill}"
    "{cpu           |       | run the C++ reference path instead of OpenCL}"
    "{weights       |       | learned edge weights: a safetensors file (docs/weights-format.md) or builtin:<name> (the embedded model, see models/README.md); prints the model and the time per stage}"
    "{help h        |       | print this help}";

bool endsWith(const std::string& s, const std::string& suffix)
{
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void writeImage(const std::string& path, const Mat& img)
{
    if (!imwrite(path, img)) CV_Error(Error::StsError, "cannot write " + path);
}

void writeDisparity(const std::string& path, const Mat& disp, int minDisparity)
{
    const Mat valid = disp > float(minDisparity) - 0.5f;
    if (endsWith(path, ".pfm"))
    {
        Mat out = disp.clone();
        out.setTo(std::numeric_limits<float>::infinity(), ~valid);  // PFM: inf = invalid
        dt::eval::writePFM(path, out);
        return;
    }
    // KITTI convention: uint16 = disparity * 256, 0 = invalid (negative disparities clipped).
    Mat out;
    disp.convertTo(out, CV_16U, 256.0);
    out.setTo(0, ~valid);
    writeImage(path, out);
}

void writeColor(const std::string& path, const Mat& disp, int minDisparity, int numDisparities)
{
    Mat n, color;
    disp.convertTo(n, CV_8U, 255.0 / numDisparities, -255.0 * minDisparity / numDisparities);
    applyColorMap(n, color, COLORMAP_JET);
    color.setTo(Scalar::all(0), disp < float(minDisparity) - 0.5f);
    writeImage(path, color);
}

// The evaluation tool's reader and metrics: PFM scale = byte order only; no pixel with GT is an
// error; pixels without a disparity count as errors (EPE over the others).
void evaluate(const Mat& disp, const std::string& gtPath, double gtScale, int minDisparity)
{
    const Mat gt = dt::eval::readDisparityGT(gtPath, dt::eval::gtFormatOf(gtPath), gtScale);
    if (gt.size() != disp.size())
        CV_Error(Error::StsUnmatchedSizes, "the ground truth and the images differ in size");
    const dt::eval::ErrorStats e =
        dt::eval::computeErrorStats(dt::eval::toFloatDisparity(disp, minDisparity), gt);
    std::printf("ground truth: %lld pixels  bad-1 %.2f%%  bad-2 %.2f%%  bad-3 %.2f%%  D1 %.2f%%  EPE %.3f px\n",
                (long long)e.count, e.bad1, e.bad2, e.bad3, e.d1, e.epe);
}

// Output files are checked before the work, so that a typo does not cost the run.
void checkOutputs(const CommandLineParser& parser)
{
    for (const char* flag : { "disparity", "color" })
        if (!parser.get<std::string>(flag).empty())
            dt::cli::checkOutputFile(parser.get<std::string>(flag), flag);
}

}  // namespace

int main(int argc, char** argv)
{
    CommandLineParser parser(argc, argv, kKeys);
    parser.about("Dense stereo with cv::dt::StereoDTMatcher (domain-transform cost aggregation)");
    if (parser.has("help") || argc < 3)
    {
        parser.printMessage();
        return argc < 3 && !parser.has("help") ? 1 : 0;
    }
    const std::string leftPath = parser.get<std::string>("@left"), rightPath = parser.get<std::string>("@right");
    const std::string dispPath = parser.get<std::string>("disparity"), colorPath = parser.get<std::string>("color");
    const std::string gtPath = parser.get<std::string>("gt");
    if (!parser.check())
    {
        parser.printErrors();
        return 1;
    }
    try
    {
        const int numDisparities = dt::cli::intFlag(parser, "max-disparity", 1, 4094);
        const int minDisparity = dt::cli::intFlag(parser, "min-disparity", -2047, 2047);
        const double gtScale = dt::cli::realFlag(parser, "gt-scale", 1e-9, 1e9);
        checkOutputs(parser);
        Mat left = imread(leftPath, IMREAD_COLOR), right = imread(rightPath, IMREAD_COLOR);
        if (left.empty() || right.empty())
        {
            std::cerr << "cannot read " << (left.empty() ? leftPath : rightPath) << "\n";
            return 1;
        }
        Ptr<dt::StereoDTMatcher> matcher = dt::StereoDTMatcher::create(numDisparities, minDisparity);
        if (parser.has("no-lr")) matcher->setDisp12MaxDiff(-1);
        if (parser.has("cpu")) matcher->setExecutionMode(dt::StereoDTMatcher::EXEC_REFERENCE);
        const std::string weights = parser.get<std::string>("weights");
        if (!weights.empty())
        {
            matcher->setWeights(weights);
            std::printf("model: %s\n", matcher->getWeightsInfo().c_str());
        }

        Mat_<float> disp;
        matcher->compute(left, right, disp);  // warm-up: builds the OpenCL programs
        TickMeter tm;
        tm.start();
        matcher->compute(left, right, disp);
        tm.stop();
        std::printf("device: %s\n", matcher->getDeviceInfo().c_str());
        std::printf("compute(): %.1f ms for %dx%d, %d disparities from %d\n", tm.getTimeMilli(),
                    left.cols, left.rows, numDisparities, minDisparity);
        if (!weights.empty())
        {
            // One more run that waits after every stage, to report where the time goes.
            matcher->setProfiling(true);
            matcher->compute(left, right, disp);
            // Host time per stage, and on OpenCL the device time from profiling events.
            const auto host = matcher->getStageTimes(), device = matcher->getStageDeviceTimes();
            for (size_t i = 0; i < host.size(); ++i)
                if (i < device.size())
                    std::printf("  %-40s %8.1f ms (device %8.1f ms)\n", host[i].first.c_str(),
                                host[i].second, device[i].second);
                else
                    std::printf("  %-40s %8.1f ms\n", host[i].first.c_str(), host[i].second);
            if (matcher->getDeviceMemoryUsage() > 0)
                std::printf("  device memory held: %.1f MiB\n", matcher->getDeviceMemoryUsage() / 1048576.0);
        }

        if (!dispPath.empty()) writeDisparity(dispPath, disp, minDisparity);
        if (!colorPath.empty()) writeColor(colorPath, disp, minDisparity, numDisparities);
        if (!gtPath.empty()) evaluate(disp, gtPath, gtScale, minDisparity);
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "error: " << e.msg << "\n";
        return 1;
    }
    catch (const std::exception& e)  // e.g. std::bad_alloc, std::filesystem errors
    {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
