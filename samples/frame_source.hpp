// SPDX-License-Identifier: Apache-2.0
// frame_source: stereo frames from a side-by-side video or from two numbered image sequences,
// and the frame-numbered output paths of the sample's video mode.
#ifndef OPENCV_DT_SAMPLES_FRAME_SOURCE_HPP
#define OPENCV_DT_SAMPLES_FRAME_SOURCE_HPP

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <string>

namespace cv { namespace dt { namespace sample {

/** True if the path is a printf pattern with one integer conversion (left_%06d.png). */
bool isFramePattern(const std::string& path);

/** The pattern with its one integer conversion (%d, %06d, %i, %u, flags and width allowed; %%
is a literal %) replaced by the index; throws cv::Exception naming the pattern when it has no such
conversion, or more than one, or another one. */
std::string formatFramePath(const std::string& pattern, int index);

/** Left and right frames, in order, from one of:
- a side-by-side video (cv::VideoCapture: any file or codec FFmpeg reads, or a numbered image
  sequence sbs_%04d.png): the left view is the left half of each frame, the right view the right
  half;
- two image sequences given as printf patterns (left_%06d.png, right_%06d.png), numbered from 0
  or, if there is no frame 0, from 1 (as cv::VideoCapture's CAP_IMAGES), up to the first missing
  number; the two must have the same length. */
class FrameSource
{
public:
    /** Opens a side-by-side video; throws if it cannot be read. */
    static FrameSource sideBySide(const std::string& video);
    /** Opens two sequences; throws if their first frames are missing or unreadable. */
    static FrameSource sequences(const std::string& leftPattern, const std::string& rightPattern);

    /** Reads the next pair (BGR images of one size); false at the end. Throws on a frame of odd
    width (side by side), sequences of different lengths, an unreadable image, or a pair whose
    views differ in size. */
    bool read(Mat& left, Mat& right);

    /** Index of the pair the last read() returned, counting from 0. */
    int index() const { return index_; }

    /** What is read, for messages. */
    const std::string& description() const { return description_; }

private:
    std::string description_, leftPattern_, rightPattern_;
    VideoCapture video_;
    Mat frame_;
    int first_ = 0, index_ = -1;
};

}}}  // namespace cv::dt::sample

#endif
