// SPDX-License-Identifier: Apache-2.0
// StereoDTMatcher's API: parameters, checked setters, FileStorage round trips, bad input.
#include "test_common.hpp"

#include <opencv2/core/ocl.hpp>

#include <cstdio>

using namespace cv;
using namespace cv::dt;

namespace {

using dttest::expectError;

Ptr<StereoDTMatcher> customized()
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(77, -5, 5);
    m->setDisp12MaxDiff(2);
    m->setSpeckleWindowSize(50);
    m->setSpeckleRange(3);
    m->setAlpha(0.25);
    m->setSigmaSpatial(12.5);
    m->setSigmaColor(44.0);
    m->setDTIterations(3);
    m->setMedianSize(5);
    m->setSubpixel(false);
    m->setFillSmoothing(false);
    m->setFillSmoothingConfidence(0.15);
    m->setExecutionMode(StereoDTMatcher::EXEC_REFERENCE);
    return m;
}

void expectSameParams(const Ptr<StereoDTMatcher>& a, const Ptr<StereoDTMatcher>& b)
{
    EXPECT_EQ(a->getNumDisparities(), b->getNumDisparities());
    EXPECT_EQ(a->getMinDisparity(), b->getMinDisparity());
    EXPECT_EQ(a->getBlockSize(), b->getBlockSize());
    EXPECT_EQ(a->getDisp12MaxDiff(), b->getDisp12MaxDiff());
    EXPECT_EQ(a->getSpeckleWindowSize(), b->getSpeckleWindowSize());
    EXPECT_EQ(a->getSpeckleRange(), b->getSpeckleRange());
    EXPECT_DOUBLE_EQ(a->getAlpha(), b->getAlpha());
    EXPECT_DOUBLE_EQ(a->getSigmaSpatial(), b->getSigmaSpatial());
    EXPECT_DOUBLE_EQ(a->getSigmaColor(), b->getSigmaColor());
    EXPECT_EQ(a->getDTIterations(), b->getDTIterations());
    EXPECT_EQ(a->getMedianSize(), b->getMedianSize());
    EXPECT_EQ(a->getSubpixel(), b->getSubpixel());
    EXPECT_EQ(a->getFillSmoothing(), b->getFillSmoothing());
    EXPECT_DOUBLE_EQ(a->getFillSmoothingConfidence(), b->getFillSmoothingConfidence());
    EXPECT_EQ(a->getExecutionMode(), b->getExecutionMode());
}

}  // namespace

TEST(ApiParameters, DefaultsAndName)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create();
    EXPECT_EQ(m->getNumDisparities(), 128);
    EXPECT_EQ(m->getMinDisparity(), 0);
    EXPECT_EQ(m->getBlockSize(), 7);
    EXPECT_EQ(m->getDisp12MaxDiff(), 1);
    EXPECT_EQ(m->getSpeckleWindowSize(), 0);
    EXPECT_DOUBLE_EQ(m->getAlpha(), 0.43);
    EXPECT_EQ(m->getDTIterations(), 1);
    EXPECT_DOUBLE_EQ(m->getSigmaSpatial(), 60.0);
    EXPECT_DOUBLE_EQ(m->getSigmaColor(), 60.0);
    EXPECT_EQ(m->getMedianSize(), 5);
    EXPECT_TRUE(m->getSubpixel());
    EXPECT_TRUE(m->getFillSmoothing());
    EXPECT_EQ(m->getFillSmoothingConfidence(), 0.0);
    EXPECT_EQ(m->getExecutionMode(), StereoDTMatcher::EXEC_AUTO);
    EXPECT_EQ(m->getDefaultName(), "StereoDTMatcher");
    EXPECT_EQ(m->getDefaultName().find('.'), std::string::npos);
}

TEST(ApiParameters, SettersRejectBadValuesWithMessages)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create();
    expectError([&] { m->setNumDisparities(0); }, "numDisparities = 0");
    expectError([&] { m->setBlockSize(4); }, "expected an odd size 3, 5 or 7");
    expectError([&] { m->setBlockSize(9); }, "blockSize");
    expectError([&] { m->setMinDisparity(5000); }, "minDisparity = 5000");
    expectError([&] { m->setSpeckleWindowSize(-1); }, "speckleWindowSize");
    expectError([&] { m->setSpeckleRange(-2); }, "speckleRange");
    expectError([&] { m->setAlpha(1.5); }, "alpha = 1.5");
    expectError([&] { m->setAlpha(std::nan("")); }, "alpha");
    expectError([&] { m->setSigmaSpatial(0); }, "sigmaSpatial");
    expectError([&] { m->setSigmaColor(-3); }, "sigmaColor");
    expectError([&] { m->setSigmaColor(std::numeric_limits<double>::infinity()); }, "sigmaColor");
    expectError([&] { m->setDTIterations(0); }, "DT iterations = 0");
    expectError([&] { m->setMedianSize(4); }, "median size = 4");
    expectError([&] { m->setExecutionMode(7); }, "execution mode = 7");
    expectError([&] { m->setFillSmoothingConfidence(1.5); },
                "fillSmoothingConfidence = 1.5; expected a peak ratio in [0, 1]");
    expectError([&] { m->setFillSmoothingConfidence(-0.1); }, "fillSmoothingConfidence = -0.1");
    expectError([&] { m->setFillSmoothingConfidence(std::nan("")); }, "fillSmoothingConfidence");
    // nothing was changed by the failed calls
    expectSameParams(m, StereoDTMatcher::create());
    EXPECT_THROW(StereoDTMatcher::create(0), cv::Exception);
}

TEST(ApiParameters, WriteReadSaveLoadRoundTrip)
{
    Ptr<StereoDTMatcher> m = customized();
    const std::string path = std::string(OPENCV_DT_BINARY_DIR) + "/matcher_roundtrip.yml";
    m->save(path);
    Ptr<StereoDTMatcher> loaded = Algorithm::load<StereoDTMatcher>(path);
    ASSERT_FALSE(loaded.empty());
    expectSameParams(m, loaded);

    FileStorage fs(".json", FileStorage::WRITE | FileStorage::MEMORY);
    m->write(fs);
    const std::string text = fs.releaseAndGetString();
    FileStorage in(text, FileStorage::READ | FileStorage::MEMORY);
    Ptr<StereoDTMatcher> r = StereoDTMatcher::create();
    r->read(in.root());
    expectSameParams(m, r);
    std::remove(path.c_str());
}

TEST(ApiParameters, ReadRejectsBadValuesAndKeepsTheMatcher)
{
    const char* yml = "%YAML:1.0\nname: StereoDTMatcher\nnumDisparities: 64\nblockSize: 4\n";
    FileStorage fs(yml, FileStorage::READ | FileStorage::MEMORY);
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create();
    expectError([&] { m->read(fs.root()); }, "blockSize");
    EXPECT_EQ(m->getNumDisparities(), 128);  // unchanged: the read is all or nothing
    FileStorage other("%YAML:1.0\nname: StereoMatcher.SGBM\n",
                      FileStorage::READ | FileStorage::MEMORY);
    expectError([&] { m->read(other.root()); }, "expected 'StereoDTMatcher'");
    FileStorage notInt("%YAML:1.0\nnumDisparities: abc\n", FileStorage::READ | FileStorage::MEMORY);
    expectError([&] { m->read(notInt.root()); }, "'numDisparities' must be an integer");
}

TEST(ApiBadInput, EveryCaseRaisesWithItsMessage)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(16);
    Mat l(40, 60, CV_8UC3, Scalar::all(1)), r = l.clone(), d;
    expectError([&] { m->compute(Mat(), r, d); }, "the left image is empty");
    expectError([&] { m->compute(l, Mat(), d); }, "the right image is empty");
    expectError([&] { m->compute(l, Mat(40, 61, CV_8UC3), d); }, "both must have the same size");
    expectError([&] { m->compute(l, Mat(40, 60, CV_8UC1), d); }, "both must have the same type");
    expectError([&] { m->compute(Mat(40, 60, CV_16UC1), Mat(40, 60, CV_16UC1), d); },
                "expected CV_8UC1 or CV_8UC3");
    expectError([&] { m->compute(Mat(40, 60, CV_8UC4), Mat(40, 60, CV_8UC4), d); },
                "expected CV_8UC1 or CV_8UC3");
    Ptr<StereoDTMatcher> wide = StereoDTMatcher::create(60);
    expectError([&] { wide->compute(l, r, d); },
                "numDisparities = 60 must be smaller than the image width 60");
    Ptr<StereoDTMatcher> shifted = StereoDTMatcher::create(16, 50);
    expectError([&] { shifted->compute(l, r, d); }, "the disparity range [50, 65]");
    Mat_<int> wrongOut;
    expectError([&] { m->compute(l, r, wrongOut); },
                "expected CV_16SC1 (disparity*16) or CV_32FC1");
}

TEST(ApiBadInput, CostVolumeLargerThanTheDevice)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(2000);
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    Mat l(3000, 4000, CV_8UC1, Scalar::all(0)), d;
    expectError([&] { m->compute(l, l, d); }, "exceeds what device");
    expectError([&] { m->compute(l, l, d); }, "96000000000 bytes");
}

TEST(ApiDevice, ExecutionModes)
{
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(8);
    Mat l = dttest::randomImage(Size(40, 20), CV_8UC3, 3), d;
    m->setExecutionMode(StereoDTMatcher::EXEC_REFERENCE);
    m->compute(l, l, d);
    EXPECT_EQ(m->getDeviceInfo().rfind("C++ reference", 0), 0u) << m->getDeviceInfo();
    m->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);  // CI must have a device: no skip here
    m->compute(l, l, d);
    EXPECT_EQ(m->getDeviceInfo().rfind("OpenCL", 0), 0u) << m->getDeviceInfo();
}
