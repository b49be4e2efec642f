// SPDX-License-Identifier: Apache-2.0
// The sample's frame input: printf patterns, two image sequences, side-by-side videos, and the
// errors for what cannot be read.
#include "frame_loop.hpp"
#include "frame_source.hpp"
#include "sample_test_util.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

using cv::dt::sample::formatFramePath;
using cv::dt::sample::FrameSource;
using sampletest::TempDir;

namespace {

cv::Mat frameImage(cv::Size size, int seed)
{
    cv::Mat m(size, CV_8UC3);
    cv::RNG(seed).fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
}

/** Writes frames first..first+count-1 of a sequence. */
void writeSequence(const std::string& pattern, int first, int count, cv::Size size, int seed)
{
    for (int i = first; i < first + count; ++i)
        ASSERT_TRUE(cv::imwrite(formatFramePath(pattern, i), frameImage(size, seed + i)));
}

/** Left frames l_%d.png (seeds 100 + number), right r_%d.png (200 + number), from `first`. */
FrameSource writePair(const TempDir& dir, int first, int leftCount, int rightCount, cv::Size size)
{
    writeSequence(dir / "l_%d.png", first, leftCount, size, 100);
    writeSequence(dir / "r_%d.png", first, rightCount, size, 200);
    return FrameSource::sequences(dir / "l_%d.png", dir / "r_%d.png");
}

std::string errorOf(FrameSource& source)
{
    cv::Mat l, r;
    try
    {
        while (source.read(l, r))
        {}
    }
    catch (const cv::Exception& e)
    {
        return e.msg;
    }
    return "";
}

}  // namespace

TEST(SampleFrames, FramePatterns)
{
    EXPECT_EQ(formatFramePath("out/disp_%06d.png", 42), "out/disp_000042.png");
    EXPECT_EQ(formatFramePath("100%%_%d.ply", 3), "100%_3.ply");
    EXPECT_EQ(formatFramePath("%-3i|", 7), "7  |");
    EXPECT_TRUE(cv::dt::sample::isFramePattern("a_%03u.png"));
    EXPECT_FALSE(cv::dt::sample::isFramePattern("a.png"));
    EXPECT_FALSE(cv::dt::sample::isFramePattern("a_%s.png"));
    EXPECT_FALSE(cv::dt::sample::isFramePattern("100%%.png"));
    EXPECT_THROW(formatFramePath("disp.png", 0), cv::Exception);
    EXPECT_THROW(formatFramePath("%d_%d.png", 0), cv::Exception);
    EXPECT_THROW(formatFramePath("%s.png", 0), cv::Exception);
    EXPECT_THROW(formatFramePath("%.png", 0), cv::Exception);
}

TEST(SampleFrames, SequencesFromOneAreReadInOrder)
{
    TempDir dir;
    const cv::Size size(20, 12);
    FrameSource source = writePair(dir, 1, 3, 3, size);
    cv::Mat l, r;
    for (int i = 0; i < 3; ++i)
    {
        ASSERT_TRUE(source.read(l, r));
        EXPECT_EQ(source.index(), i);
        EXPECT_EQ(cv::norm(l, frameImage(size, 100 + 1 + i), cv::NORM_INF), 0);  // PNG: lossless
        EXPECT_EQ(cv::norm(r, frameImage(size, 200 + 1 + i), cv::NORM_INF), 0);
    }
    EXPECT_FALSE(source.read(l, r));
}

TEST(SampleFrames, SequenceErrors)
{
    TempDir dir;
    FrameSource shorter = writePair(dir, 0, 3, 2, cv::Size(20, 12));
    std::string msg = errorOf(shorter);
    EXPECT_NE(msg.find("differ in length"), std::string::npos) << msg;
    EXPECT_NE(msg.find(dir / "r_2.png"), std::string::npos) << msg;

    EXPECT_THROW(FrameSource::sequences(dir / "none_%d.png", dir / "r_%d.png"), cv::Exception);

    writeSequence(dir / "big_%d.png", 0, 2, cv::Size(22, 12), 3);
    FrameSource sizes = FrameSource::sequences(dir / "l_%d.png", dir / "big_%d.png");
    msg = errorOf(sizes);
    EXPECT_NE(msg.find("differ in size"), std::string::npos) << msg;

    sampletest::writeText(dir / "t_0.png", "not an image");
    sampletest::writeText(dir / "u_0.png", "not an image");
    FrameSource garbage = FrameSource::sequences(dir / "t_%d.png", dir / "u_%d.png");
    msg = errorOf(garbage);
    EXPECT_NE(msg.find("cannot read the frame"), std::string::npos) << msg;
}

TEST(SampleFrames, SideBySideVideoIsSplitInHalves)
{
    TempDir dir;
    const cv::Size half(32, 24);
    {
        cv::VideoWriter writer(dir / "sbs.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                               cv::Size(2 * half.width, half.height));
        ASSERT_TRUE(writer.isOpened()) << "Debian's OpenCV writes MJPG into .avi through FFmpeg";
        for (int i = 0; i < 4; ++i)
        {
            cv::Mat frame(half.height, 2 * half.width, CV_8UC3);
            frame.colRange(0, half.width).setTo(cv::Scalar(20 * i, 40, 60));
            frame.colRange(half.width, 2 * half.width).setTo(cv::Scalar(200, 150, 10 * i));
            writer.write(frame);
        }
    }
    FrameSource source = FrameSource::sideBySide(dir / "sbs.avi");
    cv::Mat l, r;
    int n = 0;
    for (; source.read(l, r); ++n)
    {
        ASSERT_EQ(l.size(), half);
        ASSERT_EQ(r.size(), half);
        // MJPG is lossy: flat colours come back within a few levels.
        const cv::Scalar ml = cv::mean(l), mr = cv::mean(r);
        EXPECT_NEAR(ml[0], 20 * n, 4);
        EXPECT_NEAR(ml[2], 60, 4);
        EXPECT_NEAR(mr[0], 200, 4);
        EXPECT_NEAR(mr[2], 10 * n, 4);
    }
    EXPECT_EQ(n, 4);
}

TEST(SampleFrames, VideoErrors)
{
    TempDir dir;
    EXPECT_THROW(FrameSource::sideBySide(dir / "missing.avi"), cv::Exception);
    sampletest::writeText(dir / "text.avi", "not a video");
    try
    {
        FrameSource s = FrameSource::sideBySide(dir / "text.avi");
        FAIL() << "a text file opened as a video";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("not an image or video OpenCV can decode"), std::string::npos)
            << e.msg;
    }
    // A side-by-side image sequence of odd width (VideoCapture reads sequences too).
    writeSequence(dir / "odd_%02d.png", 0, 2, cv::Size(33, 10), 5);
    FrameSource odd = FrameSource::sideBySide(dir / "odd_%02d.png");
    const std::string msg = errorOf(odd);
    EXPECT_NE(msg.find("33 pixels wide"), std::string::npos) << msg;
    EXPECT_NE(msg.find("even width"), std::string::npos) << msg;
}

TEST(SampleFrames, LoopCallsComputeAndWriteOnEveryFrameUpToTheLimit)
{
    TempDir dir;
    for (int limit : { 0, 3 })
    {
        FrameSource source = writePair(dir, 0, 5, 5, cv::Size(8, 6));
        std::vector<int> written;
        int computed = 0;
        const cv::dt::sample::FrameTimes t = cv::dt::sample::runFrames(
            source, limit, [&](const cv::Mat&, const cv::Mat&) { ++computed; },
            [&](int index, const cv::Mat& left) {
                EXPECT_EQ(cv::norm(left, frameImage(cv::Size(8, 6), 100 + index), cv::NORM_INF), 0);
                written.push_back(index);
            });
        const int expected = limit == 0 ? 5 : limit;
        EXPECT_EQ(t.frames, expected);
        EXPECT_EQ(computed, expected);
        ASSERT_EQ(int(written.size()), expected);
        for (int i = 0; i < expected; ++i) EXPECT_EQ(written[i], i);
        EXPECT_GT(t.loopMs, 0.0);
    }
}
