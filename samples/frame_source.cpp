// SPDX-License-Identifier: Apache-2.0
#include "frame_source.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace cv { namespace dt { namespace sample {

namespace {

/** Position and length of the one integer conversion of a pattern; npos if there is none. */
std::pair<size_t, size_t> findConversion(const std::string& pattern)
{
    std::pair<size_t, size_t> found(std::string::npos, 0);
    for (size_t i = 0; i < pattern.size(); ++i)
    {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%')
        {
            ++i;
            continue;
        }
        size_t j = i + 1;
        while (j < pattern.size() && std::strchr("0-+ #", pattern[j])) ++j;
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j]))) ++j;
        if (j >= pattern.size() || !std::strchr("diu", pattern[j]))
            CV_Error(Error::StsBadArg, "'" + pattern +
                                           "': a frame pattern may hold only integer conversions "
                                           "(%d, %06d; %% for a literal %)");
        if (found.first != std::string::npos)
            CV_Error(Error::StsBadArg, "'" + pattern + "': a frame pattern needs exactly one %d");
        found = { i, j + 1 - i };
        i = j;
    }
    return found;
}

std::string unescapePercent(const std::string& s)
{
    std::string out;
    for (size_t i = 0; i < s.size(); ++i)
    {
        out += s[i];
        if (s[i] == '%' && i + 1 < s.size() && s[i + 1] == '%') ++i;
    }
    return out;
}

[[noreturn]] void cannotRead(const std::string& what, const std::string& path)
{
    CV_Error(Error::StsError,
             "cannot read " + what + " " + path +
                 (std::filesystem::exists(path) ? " (not an image or video OpenCV can decode)"
                                                : " (no such file)"));
}

}  // namespace

bool isFramePattern(const std::string& path)
{
    try
    {
        return findConversion(path).first != std::string::npos;
    }
    catch (const cv::Exception&)
    {
        return false;
    }
}

std::string formatFramePath(const std::string& pattern, int index)
{
    const auto conv = findConversion(pattern);
    if (conv.first == std::string::npos)
        CV_Error(Error::StsBadArg,
                 "'" + pattern +
                     "' is not a frame pattern: with video input every output "
                     "is one file per frame, named by a pattern with one %d (e.g. out_%06d.png)");
    char number[64];
    std::snprintf(number, sizeof number,
                  ("%" + pattern.substr(conv.first + 1, conv.second - 1)).c_str(), index);
    return unescapePercent(pattern.substr(0, conv.first)) + number +
           unescapePercent(pattern.substr(conv.first + conv.second));
}

FrameSource FrameSource::sideBySide(const std::string& video)
{
    FrameSource s;
    s.description_ = "side-by-side video " + video;
    // Checked first: VideoCapture's backends log their own warnings for a missing file. A
    // pattern (sbs_%04d.png) is a sequence of side-by-side images, which VideoCapture reads too.
    const std::string first = isFramePattern(video) ? formatFramePath(video, 0) : video;
    if (!std::filesystem::is_regular_file(first) &&
        !(isFramePattern(video) && std::filesystem::is_regular_file(formatFramePath(video, 1))))
        cannotRead("the video", first);
    if (!s.video_.open(video, CAP_ANY) || !s.video_.isOpened()) cannotRead("the video", video);
    return s;
}

FrameSource FrameSource::sequences(const std::string& leftPattern, const std::string& rightPattern)
{
    FrameSource s;
    s.description_ = "image sequences " + leftPattern + " and " + rightPattern;
    s.leftPattern_ = leftPattern;
    s.rightPattern_ = rightPattern;
    s.first_ = std::filesystem::exists(formatFramePath(leftPattern, 0)) ? 0 : 1;
    if (!std::filesystem::exists(formatFramePath(leftPattern, s.first_)))
        CV_Error(Error::StsError, "the sequence " + leftPattern + " has no frame 0 or 1 (" +
                                      formatFramePath(leftPattern, s.first_) + " does not exist)");
    return s;
}

bool FrameSource::read(Mat& left, Mat& right)
{
    if (video_.isOpened())
    {
        if (!video_.read(frame_) || frame_.empty()) return false;
        ++index_;
        if (frame_.cols % 2 != 0)
            CV_Error(Error::StsBadSize, description_ + ": frame " + std::to_string(index_) +
                                            " is " + std::to_string(frame_.cols) +
                                            " pixels wide; a side-by-side frame "
                                            "must have an even width (left half, right half)");
        // Copied into continuous images (the halves are strided views); same-size frames reuse
        // the caller's buffers.
        frame_.colRange(0, frame_.cols / 2).copyTo(left);
        frame_.colRange(frame_.cols / 2, frame_.cols).copyTo(right);
        return true;
    }
    const int number = first_ + index_ + 1;
    const std::string l = formatFramePath(leftPattern_, number),
                      r = formatFramePath(rightPattern_, number);
    const bool hasLeft = std::filesystem::exists(l), hasRight = std::filesystem::exists(r);
    if (!hasLeft && !hasRight) return false;
    if (hasLeft != hasRight)
        CV_Error(Error::StsUnmatchedSizes, "the sequences differ in length: " + (hasLeft ? l : r) +
                                               " exists but " + (hasLeft ? r : l) + " does not");
    left = imread(l, IMREAD_COLOR);
    if (left.empty()) cannotRead("the frame", l);
    right = imread(r, IMREAD_COLOR);
    if (right.empty()) cannotRead("the frame", r);
    if (left.size() != right.size())
        CV_Error(Error::StsUnmatchedSizes, l + " and " + r + " differ in size");
    ++index_;
    return true;
}

}}}  // namespace cv::dt::sample
