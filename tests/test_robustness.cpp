// SPDX-License-Identifier: Apache-2.0
// Issue 16: sizes, parameters and inputs that used to crash or be silently wrong get a
// cv::Exception saying what is wrong; weights gone NaN never leave the documented output range;
// a matcher shared by threads, and matchers in separate threads, give the single-threaded maps.
#include "stages/edge_cnn.hpp"
#include "stages/stages.hpp"
#include "test_common.hpp"
#include "volume_limits.hpp"

#include <climits>
#include <limits>
#include <thread>

using namespace cv;
using namespace cv::dt;

namespace {

template <class F> void expectError(F f, const std::vector<std::string>& parts)
{
    try
    {
        f();
        ADD_FAILURE() << "no exception; expected one saying '" << parts.front() << "'";
    }
    catch (const cv::Exception& e)
    {
        for (const std::string& p : parts)
            EXPECT_NE(e.msg.find(p), std::string::npos) << "'" << p << "' not in: " << e.msg;
    }
}

const float kNaN = std::numeric_limits<float>::quiet_NaN();

}  // namespace

// create(4094, -2047) on 1x1049089 images crashed the reference path (cols * numDisparities
// overflowed an int); width 600000 gave an unclear assert. Both paths refuse them by the limit.
TEST(RobustSizes, WideImagesAreRefusedOnBothPaths)
{
    for (int width : { 1049089, 600000, 65536 })
        for (int mode : { StereoDTMatcher::EXEC_REFERENCE, StereoDTMatcher::EXEC_OPENCL })
        {
            const Mat img = dttest::randomImage(Size(width, 1), CV_8UC1, 3);
            Ptr<StereoDTMatcher> m = StereoDTMatcher::create(4094, -2047);
            m->setExecutionMode(mode);
            Mat disp;
            expectError([&] { m->compute(img, img, disp); },
                        { cv::format("the images are %dx1", width), "at most 65535 pixels" });
        }
}

// Sides within 65,535 but more than INT_MAX / 4 pixels: the kernels' 32-bit byte offsets into a
// CV_32F map would overflow. The image is allocated, never written (validated before any work).
TEST(RobustSizes, ImagesOfMoreThanIntMaxOverFourPixelsAreRefusedOnBothPaths)
{
    const Mat img(23200, 23200, CV_8UC1);
    for (int mode : { StereoDTMatcher::EXEC_REFERENCE, StereoDTMatcher::EXEC_OPENCL })
    {
        Ptr<StereoDTMatcher> m = StereoDTMatcher::create(8);
        m->setExecutionMode(mode);
        Mat disp;
        expectError(
            [&] { m->compute(img, img, disp); },
            { "the images are 23200x23200 = 538240000 pixels", "at most 536870911 pixels" });
    }
}

TEST(RobustSizes, VolumeLimitsAreCountedIn64Bits)
{
    // Volumes larger than the memory, with the numbers (a row of the largest volume fits an
    // int: matcher.cpp asserts it at compile time).
    const int64_t bytes = int64_t(65535) * 65535 * 4094 * 4;
    EXPECT_EQ(volumeBytes(Size(65535, 65535), 4094), bytes);
    expectError([] { checkHostVolume(Size(65535, 65535), 4094, int64_t(64) << 30); },
                { cv::format("= %lld bytes", (long long)bytes), "68719476736 bytes" });
    EXPECT_NO_THROW(checkHostVolume(Size(640, 480), 128, int64_t(1) << 30));
    EXPECT_GT(hostMemoryBytes(), 0);
}

TEST(RobustParameters, SpeckleRangeAndSigmasKeepTheirArithmeticFinite)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create();
    // 16 * speckleRange overflowed an int from 134217728 on: every pixel became invalid.
    expectError([&] { m->setSpeckleRange(134217728); },
                { "speckleRange = 134217728", "0..134217727" });
    EXPECT_NO_THROW(m->setSpeckleRange(134217727));
    // sigma 1e-300 became a float 0 and compute() failed an internal assert.
    expectError([&] { m->setSigmaSpatial(1e-300); }, { "sigmaSpatial = 1e-300", "[1e-06, 1e+06]" });
    expectError([&] { m->setSigmaColor(1e300); }, { "sigmaColor = 1e+300", "[1e-06, 1e+06]" });
    EXPECT_EQ(m->getSigmaSpatial(), 60.0);
}

// The ends of the sigmas' range run on both paths, bitwise alike, within the range; a huge
// speckleRange filters like OpenCV's filterSpeckles (nothing removed for a smooth map).
TEST(RobustParameters, ExtremeValidParametersComputeOnBothPaths)
{
    Mat left, right;
    dttest::shiftedPair(Size(64, 40), CV_8UC3, 6, 11, left, right);
    for (double sigma : { stages::kMinSigma, stages::kMaxSigma })
    {
        Mat out[2];
        for (int i = 0; i < 2; ++i)
        {
            Ptr<StereoDTMatcher> m = StereoDTMatcher::create(16);
            m->setSigmaSpatial(sigma);
            m->setSigmaColor(sigma);
            m->setSpeckleWindowSize(20);
            m->setSpeckleRange(134217727);
            m->setExecutionMode(i ? StereoDTMatcher::EXEC_OPENCL : StereoDTMatcher::EXEC_REFERENCE);
            m->compute(left, right, out[i]);
            double lo, hi;
            minMaxLoc(out[i], &lo, &hi);
            EXPECT_GE(lo, -16) << sigma;
            EXPECT_LE(hi, 15 * 16) << sigma;
        }
        EXPECT_EQ(norm(out[0], out[1], NORM_INF), 0) << "sigma " << sigma;
    }
}

TEST(RobustParameters, SetWeightsOnADirectoryIsACvException)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create();
    expectError([&] { m->setWeights(OPENCV_DT_TESTS_DIR); }, { "is a directory" });
    EXPECT_EQ(m->getWeightsInfo().rfind("classical", 0), 0u);
}

// Weights that misbehave anyway (the loader foresees what it can): NaN edge weights become 0 on
// both paths, bitwise alike, and any disparity outside the range (NaN included) is written as
// invalid, not as minDisparity + numDisparities.
class RobustOutput : public dttest::OclStageTest
{};

TEST_F(RobustOutput, NaNWeightsBecomeNoLink)
{
    const int cin = 2, cout = 2, rows = 5, cols = 37;
    Mat in(cin * rows, cols, CV_32F), w(cout, cin, CV_32F, Scalar(0.5)),
        b(1, cout, CV_32F, Scalar(0.1));
    randu(in, -2, 2);
    const float inf = std::numeric_limits<float>::infinity();
    in.at<float>(3, 7) = kNaN;  // both maps NaN at (7, 3)
    in.at<float>(1, 36) = inf;  // both channels inf at (36, 1): the second map is inf - inf
    in.at<float>(rows + 1, 36) = inf;
    w.at<float>(1, 0) = -0.5f;
    Mat ref;
    cnn::conv1x1(in, cin, w, b, cnn::ACT_SIGMOID_EXP, 1.7f, ref);
    UMat dev;
    cnn::conv1x1(in.getUMat(ACCESS_READ), cin, w.getUMat(ACCESS_READ), b.getUMat(ACCESS_READ),
                 cnn::ACT_SIGMOID_EXP, 1.7f, dev);
    const Mat devm = dev.getMat(ACCESS_READ);
    for (const Mat& out : { ref, devm })
    {
        EXPECT_TRUE(checkRange(out, true, nullptr, 0.0, 1.0 + 1e-6));
        EXPECT_EQ(out.at<float>(3, 7), 0.0f);
        EXPECT_EQ(out.at<float>(rows + 3, 7), 0.0f);
        EXPECT_EQ(out.at<float>(rows + 1, 36), 0.0f);
        EXPECT_GT(out.at<float>(1, 36), 0.0f);  // sigmoid(inf) = 1: a finite W
    }
    EXPECT_LE(norm(ref, devm, NORM_INF), 1e-6);  // the kernels' exp is within 2 ulp

    // A prior model's exponents gone NaN give W = 0 too.
    const Mat img = dttest::randomImage(Size(cols, rows), CV_8UC3, 4);
    Mat hor(rows, cols, CV_32F, Scalar(0.7)), vert(rows, cols, CV_32F, Scalar(kNaN));
    UMat uhor = hor.getUMat(ACCESS_READ).clone(), uvert = vert.getUMat(ACCESS_READ).clone();
    cnn::priorWeights(img, 0.02f, 0.03f, hor, vert);
    cnn::priorWeights(img.getUMat(ACCESS_READ), 0.02f, 0.03f, uhor, uvert);
    EXPECT_EQ(countNonZero(vert), 0);
    EXPECT_TRUE(checkRange(hor, true, nullptr, 0.0, 1.0));
    EXPECT_LE(norm(hor, uhor.getMat(ACCESS_READ), NORM_INF), 1e-6);
    EXPECT_EQ(countNonZero(uvert.getMat(ACCESS_READ)), 0);
}

TEST_F(RobustOutput, OutOfRangeDisparitiesBecomeInvalid)
{
    stages::DisparityRange range;
    range.minDisparity = -3;
    range.numDisparities = 10;  // [-3, 6]
    Mat disp = (Mat_<float>(1, 8) << kNaN, 7.0f, 6.5f, 6.4f, -3.5f, -3.6f, 2.25f,
                std::numeric_limits<float>::infinity());
    for (int type : { CV_16S, CV_32F })
    {
        Mat ref(disp.size(), type);
        stages::toOutput(disp, range, ref);
        UMat dev(disp.size(), type);
        stages::toOutput(disp.getUMat(ACCESS_READ), range, dev);
        Mat expected = (Mat_<float>(1, 8) << -4, -4, 6.5f, 6.4f, -3.5f, -4, 2.25f, -4);
        if (type == CV_16S) expected = (Mat_<short>(1, 8) << -64, -64, 104, 102, -56, -64, 36, -64);
        EXPECT_EQ(norm(ref, expected, NORM_INF), 0) << ref;
        EXPECT_EQ(norm(ref, dev.getMat(ACCESS_READ), NORM_INF), 0) << type;
    }
}

// Thread safety (the header's note): one matcher shared by two threads serializes compute()
// and gives the single-threaded map every time; separate matchers run in parallel.
namespace {

Mat computeOnce(StereoDTMatcher& m, const Mat& left, const Mat& right)
{
    Mat disp;
    m.compute(left, right, disp);
    return disp;
}

void runThreads(int n, const std::function<void(int)>& body)
{
    std::vector<std::thread> threads;
    for (int i = 0; i < n; ++i) threads.emplace_back(body, i);
    for (std::thread& t : threads) t.join();
}

}  // namespace

TEST(RobustThreads, SharedMatcherGivesTheSingleThreadedResult)
{
    Mat left[2], right[2];
    dttest::shiftedPair(Size(96, 48), CV_8UC3, 7, 21, left[0], right[0]);
    dttest::shiftedPair(Size(80, 56), CV_8UC1, 4, 22, left[1], right[1]);  // another size
    for (int mode : { StereoDTMatcher::EXEC_OPENCL, StereoDTMatcher::EXEC_REFERENCE })
    {
        Ptr<StereoDTMatcher> m = StereoDTMatcher::create(32);
        m->setExecutionMode(mode);
        const Mat expected[2] = { computeOnce(*m, left[0], right[0]),
                                  computeOnce(*m, left[1], right[1]) };
        std::vector<double> diff(2, -1);
        std::vector<std::string> errors(2);
        runThreads(2, [&](int t) {
            try
            {
                double worst = 0;
                for (int i = 0; i < 6; ++i)
                {
                    const int k = (i + t) % 2;
                    worst = std::max(
                        worst, norm(computeOnce(*m, left[k], right[k]), expected[k], NORM_INF));
                    m->setSpeckleWindowSize(0);  // setters and getters from both threads too
                    (void)m->getDeviceInfo();
                }
                diff[size_t(t)] = worst;
            }
            catch (const std::exception& e)
            {
                errors[size_t(t)] = e.what();
            }
        });
        for (int t = 0; t < 2; ++t)
        {
            EXPECT_EQ(errors[size_t(t)], "") << "mode " << mode;
            EXPECT_EQ(diff[size_t(t)], 0) << "thread " << t << " mode " << mode;
        }
    }
}

TEST(RobustThreads, SeparateMatchersInSeparateThreadsAreCorrect)
{
    const int kThreads = 3;
    Mat left, right;
    dttest::shiftedPair(Size(96, 48), CV_8UC3, 7, 23, left, right);
    auto modeOf = [](int t) {
        return t == 2 ? StereoDTMatcher::EXEC_REFERENCE : StereoDTMatcher::EXEC_OPENCL;
    };
    Mat expected[2];  // per path, single-threaded
    for (int t : { 0, 2 })
    {
        Ptr<StereoDTMatcher> single = StereoDTMatcher::create(32);
        single->setExecutionMode(modeOf(t));
        expected[t / 2] = computeOnce(*single, left, right);
        // The shifted pair's disparity is 7 (x 16) away from the borders: the map is right,
        // not only equal.
        EXPECT_EQ(expected[t / 2].at<short>(24, 48), 7 * 16);
    }
    std::vector<double> diff(kThreads, -1);
    std::vector<std::string> errors(kThreads);
    runThreads(kThreads, [&](int t) {
        try
        {
            Ptr<StereoDTMatcher> m = StereoDTMatcher::create(32);
            m->setExecutionMode(modeOf(t));
            double worst = 0;
            for (int i = 0; i < 4; ++i)
                worst =
                    std::max(worst, norm(computeOnce(*m, left, right), expected[t / 2], NORM_INF));
            diff[size_t(t)] = worst;
        }
        catch (const std::exception& e)
        {
            errors[size_t(t)] = e.what();
        }
    });
    for (int t = 0; t < kThreads; ++t)
    {
        EXPECT_EQ(errors[size_t(t)], "") << t;
        EXPECT_EQ(diff[size_t(t)], 0) << "thread " << t;
    }
}
