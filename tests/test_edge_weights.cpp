// SPDX-License-Identifier: Apache-2.0
// Stage 2 (classical edge weights): OpenCL against the C++ reference, and the formula.
#include "stage_cases.hpp"
#include "stages/stages.hpp"
#include "test_common.hpp"

#include <cmath>

using namespace cv;
using namespace cv::dt;
using dttest::StageCase;

class EdgeWeightsStage : public dttest::OclStageTest,
                         public ::testing::WithParamInterface<StageCase>
{};

TEST_P(EdgeWeightsStage, OpenCLMatchesReference)
{
    const StageCase c = GetParam();
    Mat storage;
    Mat img = dttest::caseImage(c, 21, storage);
    Mat wh, wv;
    stages::edgeWeights(img, 20.0f, 30.0f, wh, wv);
    UMat uimg = img.getUMat(ACCESS_READ), uwh, uwv;
    stages::edgeWeights(uimg, 20.0f, 30.0f, uwh, uwv);
    // exp() of OpenCL C may differ from std::exp by a few ulp.
    EXPECT_LE(dttest::maxRelDiff(wh, uwh.getMat(ACCESS_READ)), 1e-6) << c;
    EXPECT_LE(dttest::maxRelDiff(wv, uwv.getMat(ACCESS_READ)), 1e-6) << c;
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, EdgeWeightsStage, ::testing::ValuesIn(dttest::stageCases()));

TEST(EdgeWeightsReference, Formula)
{
    Mat img(2, 3, CV_8UC3, Scalar(10, 20, 30));
    img.at<Vec3b>(0, 2) = Vec3b(13, 20, 36);  // sum |dI| = 9 against (0,1)
    img.at<Vec3b>(1, 0) = Vec3b(10, 25, 30);  // sum |dI| = 5 against (0,0)
    Mat wh, wv;
    const double ss = 20, sc = 30;
    stages::edgeWeights(img, float(ss), float(sc), wh, wv);
    auto W = [&](double s) { return std::exp(-std::sqrt(2.0) / ss * (1 + ss / sc * s)); };
    EXPECT_EQ(wh.at<float>(0, 0), 0.0f);  // no left neighbour
    EXPECT_EQ(wv.at<float>(0, 1), 0.0f);  // no upper neighbour
    EXPECT_NEAR(wh.at<float>(0, 1), W(0), 1e-6);
    EXPECT_NEAR(wh.at<float>(0, 2), W(9), 1e-6);
    EXPECT_NEAR(wv.at<float>(1, 0), W(5), 1e-6);
    EXPECT_NEAR(wh.at<float>(1, 1), W(5), 1e-6);  // (1,1) against (1,0)
}
