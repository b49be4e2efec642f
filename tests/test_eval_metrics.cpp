// SPDX-License-Identifier: Apache-2.0
// Metric functions of tools/common on known inputs, and the evaluation pipeline of
// stereo_dt_eval on two bundled scenes.
#include "../tools/eval/evaluation.hpp"
#include "disparity_io.hpp"  // tools/common

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

using namespace cv::dt::eval;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

cv::Mat rampGT(int w = 40, int h = 10, float base = 10.f)
{
    cv::Mat gt(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) gt.at<float>(y, x) = base + 0.25f * x;
    return gt;
}

std::string indexPath()
{
    const std::string bundled = std::string(OPENCV_DT_DATA_DIR) + "/index.json";
    if (std::filesystem::exists(bundled)) return bundled;
    return "/work/shared/data/stereo/index.json";
}

// The bundled scene `name`, loaded (fails the test when the index lacks it).
SceneData loadNamedScene(const std::vector<SceneInfo>& scenes, const std::string& name)
{
    auto info = std::find_if(scenes.begin(), scenes.end(),
                             [&](const SceneInfo& s) { return s.scene == name; });
    if (info == scenes.end()) throw std::runtime_error("no scene " + name + " in " + indexPath());
    return loadScene(*info);
}

}  // namespace

TEST(EvalMetrics, PerfectPredictionHasNoErrorAndFullDensity)
{
    const cv::Mat gt = rampGT();
    for (InvalidPolicy p : { INVALID_AS_ERROR, INVALID_FILLED })
    {
        const ErrorStats s = computeErrorStats(gt.clone(), gt, cv::Mat(), p);
        EXPECT_EQ(s.count, gt.total());
        EXPECT_EQ(s.validPred, gt.total());
        EXPECT_DOUBLE_EQ(s.density, 100.0);
        EXPECT_DOUBLE_EQ(s.bad1, 0.0);
        EXPECT_DOUBLE_EQ(s.bad2, 0.0);
        EXPECT_DOUBLE_EQ(s.bad3, 0.0);
        EXPECT_DOUBLE_EQ(s.d1, 0.0);
        EXPECT_DOUBLE_EQ(s.epe, 0.0);
    }
}

TEST(EvalMetrics, PixelsWithoutGTOrOutsideMaskAreIgnored)
{
    cv::Mat gt = rampGT();
    gt.colRange(0, 10).setTo(0);                                   // no GT
    gt.at<float>(5, 20) = std::numeric_limits<float>::infinity();  // no GT (PFM style)
    cv::Mat pred = gt + 100.f;                                     // every pixel wrong
    cv::Mat mask(gt.size(), CV_8U, cv::Scalar(255));
    mask.rowRange(0, 5).setTo(0);
    const ErrorStats s = computeErrorStats(pred, gt, mask);
    EXPECT_EQ(s.count, 5 * 30 - 1);
    EXPECT_DOUBLE_EQ(s.bad1, 100.0);
}

TEST(EvalMetrics, KnownShiftGivesKnownCounts)
{
    const cv::Mat gt = rampGT(40, 10, 100.f);  // gt >= 100: 5% of gt >= 5 px
    cv::Mat pred = gt.clone();
    // Column bands with errors 0.5, 1.5, 2.5, 4, 6 px (8 columns each).
    const float err[5] = { 0.5f, 1.5f, 2.5f, 4.f, 6.f };
    for (int b = 0; b < 5; ++b) pred.colRange(8 * b, 8 * b + 8) += err[b];
    const ErrorStats s = computeErrorStats(pred, gt);
    EXPECT_EQ(s.count, 400);
    EXPECT_NEAR(s.bad1, 80.0, 1e-9);  // 1.5, 2.5, 4, 6
    EXPECT_NEAR(s.bad2, 60.0, 1e-9);  // 2.5, 4, 6
    EXPECT_NEAR(s.bad3, 40.0, 1e-9);  // 4, 6
    // D1: > 3 px and > 5% of gt (5..5.975 px): only the 6 px band.
    EXPECT_NEAR(s.d1, 20.0, 1e-9);
    EXPECT_NEAR(s.epe, (0.5 + 1.5 + 2.5 + 4 + 6) / 5, 1e-5);
}

TEST(EvalMetrics, D1FivePercentRule)
{
    EXPECT_FALSE(isD1Outlier(3.0f, 10.f));   // not > 3 px
    EXPECT_TRUE(isD1Outlier(3.5f, 10.f));    // > 3 px and > 0.5 px
    EXPECT_FALSE(isD1Outlier(3.5f, 100.f));  // > 3 px but not > 5 px
    EXPECT_TRUE(isD1Outlier(-5.5f, 100.f));  // sign does not matter
    // On maps: gt 40 (5% = 2 px: the 3 px rule decides) and gt 200 (5% = 10 px).
    cv::Mat gt(1, 4, CV_32F), pred(1, 4, CV_32F);
    gt.at<float>(0) = 40;
    pred.at<float>(0) = 44;  // 4 px > 3 and > 2: outlier
    gt.at<float>(1) = 200;
    pred.at<float>(1) = 204;  // 4 px < 10: not an outlier (bad-3 though)
    gt.at<float>(2) = 200;
    pred.at<float>(2) = 189;  // 11 px > 10: outlier
    gt.at<float>(3) = 40;
    pred.at<float>(3) = 42.5;  // 2.5 px: neither
    const ErrorStats s = computeErrorStats(pred, gt);
    EXPECT_DOUBLE_EQ(s.d1, 50.0);
    EXPECT_DOUBLE_EQ(s.bad3, 75.0);
}

TEST(EvalMetrics, InvalidPixelsAsErrorsVersusFilled)
{
    // Row: gt = 20 everywhere, prediction 20 except an invalid hole between 30 (left) and 20
    // (right): filling takes the smaller neighbour (20) and the hole becomes correct.
    cv::Mat gt(1, 10, CV_32F, cv::Scalar(20.f));
    cv::Mat pred = gt.clone();
    pred.at<float>(0, 2) = 30.f;
    for (int x = 3; x < 6; ++x) pred.at<float>(0, x) = kNaN;
    const ErrorStats raw = computeErrorStats(pred, gt, cv::Mat(), INVALID_AS_ERROR);
    EXPECT_EQ(raw.count, 10);
    EXPECT_EQ(raw.validPred, 7);
    EXPECT_NEAR(raw.density, 70.0, 1e-9);
    EXPECT_NEAR(raw.bad1, 40.0, 1e-9);  // the 3 invalid + the 30
    EXPECT_NEAR(raw.d1, 40.0, 1e-9);
    EXPECT_NEAR(raw.epe, 10.0 / 7.0, 1e-6);  // over the 7 valid pixels
    const ErrorStats filled = computeErrorStats(pred, gt, cv::Mat(), INVALID_FILLED);
    EXPECT_NEAR(filled.density, 70.0, 1e-9);  // density is measured before filling
    EXPECT_NEAR(filled.bad1, 10.0, 1e-9);     // only the 30
    EXPECT_NEAR(filled.epe, 1.0, 1e-6);

    const cv::Mat f = fillInvalidKitti(pred);
    for (int x = 3; x < 6; ++x) EXPECT_EQ(f.at<float>(0, x), 20.f);
}

TEST(EvalMetrics, FillExtendsBordersAndEmptyRows)
{
    cv::Mat d(2, 6, CV_32F, cv::Scalar(kNaN));
    d.at<float>(0, 2) = 7.f;
    d.at<float>(0, 3) = 9.f;
    const cv::Mat f = fillInvalidKitti(d);
    const float row0[6] = { 7, 7, 7, 9, 9, 9 };
    for (int x = 0; x < 6; ++x)
    {
        EXPECT_EQ(f.at<float>(0, x), row0[x]) << x;
        EXPECT_EQ(f.at<float>(1, x), 0.f) << x;
    }
    EXPECT_TRUE(std::isnan(d.at<float>(0, 0)));  // input untouched
}

TEST(EvalMetrics, ToFloatDisparityMarksInvalid)
{
    cv::Mat d16(1, 3, CV_16S);
    d16.at<short>(0) = -16;  // (minDisparity - 1) * 16 with minDisparity = 0
    d16.at<short>(1) = 0;
    d16.at<short>(2) = 40;
    const cv::Mat f = toFloatDisparity(d16, 0);
    EXPECT_TRUE(std::isnan(f.at<float>(0)));
    EXPECT_EQ(f.at<float>(1), 0.f);
    EXPECT_EQ(f.at<float>(2), 2.5f);
}

TEST(EvalMetrics, PFMRoundTrip)
{
    const std::string path =
        (std::filesystem::temp_directory_path() / "opencv_dt_eval_test.pfm").string();
    {
        std::ofstream f(path, std::ios::binary);
        f << "Pf\n3 2\n-1.0\n";
        const float rows[2][3] = {
            { 4, 5, 6 }, { 1, 2, std::numeric_limits<float>::infinity() }
        };  // bottom row first
        f.write(reinterpret_cast<const char*>(rows), sizeof(rows));
    }
    const cv::Mat m = readPFM(path);
    ASSERT_EQ(m.size(), cv::Size(3, 2));
    EXPECT_EQ(m.at<float>(0, 0), 1.f);
    EXPECT_TRUE(std::isinf(m.at<float>(0, 2)));
    EXPECT_EQ(m.at<float>(1, 2), 6.f);
    std::filesystem::remove(path);
}

// Issue 16: the sample read GT PFMs through cv::imread, which divides by the scale field; the
// one reader (tools/common) takes only its sign, the byte order, as the benchmarks' tools do.
TEST(EvalMetrics, PFMScaleGivesOnlyTheByteOrder)
{
    const std::string path =
        (std::filesystem::temp_directory_path() / "opencv_dt_scale_test.pfm").string();
    cv::Mat map =
        (cv::Mat_<float>(2, 3) << 1, 2, 3, 4.5f, 5, std::numeric_limits<float>::infinity());
    writePFM(path, map);
    const cv::Mat back = readPFM(path);
    EXPECT_EQ(cv::norm(back.colRange(0, 2), map.colRange(0, 2), cv::NORM_INF), 0);
    EXPECT_EQ(back.at<float>(0, 2), 3.f);
    EXPECT_TRUE(std::isinf(back.at<float>(1, 2)));
    for (const char* scale : { "-4.0", "-0.25" })  // little-endian, any magnitude
    {
        std::ofstream f(path, std::ios::binary);
        f << "Pf\n3 2\n" << scale << "\n";
        for (int y = 1; y >= 0; --y) f.write(reinterpret_cast<const char*>(map.ptr<float>(y)), 12);
    }
    const cv::Mat m = readPFM(path);
    EXPECT_EQ(m.at<float>(0, 2), 3.f);
    EXPECT_EQ(m.at<float>(1, 0), 4.5f);
    {
        std::ofstream f(path, std::ios::binary);  // big-endian, scale 2
        f << "Pf\n1 1\n2.0\n";
        const unsigned char be[4] = { 0x40, 0x90, 0x00, 0x00 };  // 4.5f
        f.write(reinterpret_cast<const char*>(be), 4);
    }
    EXPECT_EQ(readPFM(path).at<float>(0, 0), 4.5f);
    // No pixel with GT: an error, not a table of zeros.
    writePFM(path, cv::Mat(4, 4, CV_32F, cv::Scalar(0)));
    EXPECT_THROW(readDisparityGT(path, "pfm", 1.0), cv::Exception);
    std::filesystem::remove(path);
}

// stereo_dt_eval's evaluation on tsukuba + venus: every number in the results and the markdown
// table equals what the metric functions give on the method's disparity map.
TEST(EvalTool, TsukubaVenusTableMatchesMetrics)
{
    const std::vector<SceneInfo> scenes = listScenes(indexPath());
    std::vector<Method> methods = { makeSGBMMethod(cv::StereoSGBM::MODE_SGBM_3WAY), makeBMMethod(),
                                    makeDTMethod("dt", "") };
    EvalOptions opt;
    opt.sceneFilter = { "tsukuba", "venus" };
    opt.keepDisparities = true;
    const EvalResult res = evaluateDataset(scenes, methods, opt);
    ASSERT_EQ(res.scenes.size(), 2u * methods.size());
    ASSERT_EQ(res.means.size(), methods.size());
    const std::string table = markdownTables(res, methods);
    const std::string csv = csvTable(res);

    for (const SceneResult& r : res.scenes)
    {
        SCOPED_TRACE(r.scene + " " + r.method);
        auto info = std::find_if(scenes.begin(), scenes.end(),
                                 [&](const SceneInfo& s) { return s.scene == r.scene; });
        ASSERT_NE(info, scenes.end());
        const SceneData d = loadScene(*info);
        ASSERT_FALSE(d.noc.empty());  // both scenes have mask_nonocc
        ASSERT_EQ(r.regions.size(), 2u);
        EXPECT_EQ(r.ndisp, info->ndisp);
        for (const RegionResult& reg : r.regions)
        {
            const cv::Mat mask = reg.region == "noc" ? d.noc : cv::Mat();
            for (InvalidPolicy p : { INVALID_AS_ERROR, INVALID_FILLED })
            {
                const ErrorStats want = computeErrorStats(r.disparity, d.gt, mask, p);
                const ErrorStats& got = p == INVALID_FILLED ? reg.filled : reg.raw;
                EXPECT_EQ(got.count, want.count);
                EXPECT_DOUBLE_EQ(got.bad1, want.bad1);
                EXPECT_DOUBLE_EQ(got.bad2, want.bad2);
                EXPECT_DOUBLE_EQ(got.bad3, want.bad3);
                EXPECT_DOUBLE_EQ(got.d1, want.d1);
                EXPECT_DOUBLE_EQ(got.epe, want.epe);
                EXPECT_DOUBLE_EQ(got.density, want.density);
                const std::string row =
                    "| middlebury2001 | " + r.scene + " | " + r.method + " | " + reg.region +
                    " | " +
                    cv::format("%.2f | %.2f | %.2f | %.2f | %.2f | %.2f |", want.density, want.bad1,
                               want.bad2, want.bad3, want.d1, want.epe);
                EXPECT_NE(table.find(row), std::string::npos) << row;
                EXPECT_NE(csv.find(cv::format(",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,", want.density,
                                              want.bad1, want.bad2, want.bad3, want.d1, want.epe)),
                          std::string::npos);
            }
            // GT pixel counts: tsukuba has 0 borders, venus is dense.
            EXPECT_GT(reg.raw.count, 0);
        }
        // Sanity bounds: all three methods are reasonable on these easy scenes.
        EXPECT_LT(r.regions[1].filled.bad3, 20.0);
    }
    // The dataset mean is the mean of the two scenes.
    for (const SceneResult& m : res.means)
    {
        std::vector<const SceneResult*> s;
        for (const auto& r : res.scenes)
            if (r.method == m.method) s.push_back(&r);
        ASSERT_EQ(s.size(), 2u);
        EXPECT_EQ(m.scenes, 2);
        EXPECT_NEAR(m.regions[0].raw.bad1,
                    0.5 * (s[0]->regions[0].raw.bad1 + s[1]->regions[0].raw.bad1), 1e-9);
        EXPECT_NEAR(m.regions[1].filled.d1,
                    0.5 * (s[0]->regions[1].filled.d1 + s[1]->regions[1].filled.d1), 1e-9);
    }
}

// ---- where the errors are (issue 20): the regions of the breakdown on synthetic inputs ----

// 30x20, GT 5 everywhere: the 8 px frame holds all but the 14x4 centre, x < 5 is unmatchable.
// A side's band is `width` rows or columns of that edge, clipped to the image.
TEST(ErrorRegions, BorderSideMasksAreTheEdgesBands)
{
    const cv::Size size(7, 5);
    const cv::Mat top = borderSideMask(size, 2, BORDER_TOP),
                  bottom = borderSideMask(size, 2, BORDER_BOTTOM),
                  left = borderSideMask(size, 2, BORDER_LEFT),
                  right = borderSideMask(size, 2, BORDER_RIGHT);
    EXPECT_EQ(cv::countNonZero(top), 14);
    EXPECT_EQ(cv::countNonZero(top.rowRange(0, 2)), 14);
    EXPECT_EQ(cv::countNonZero(bottom.rowRange(3, 5)), 14);
    EXPECT_EQ(cv::countNonZero(left.colRange(0, 2)), 10);
    EXPECT_EQ(cv::countNonZero(right.colRange(5, 7)), 10);
    EXPECT_EQ(cv::countNonZero(right), 10);
    EXPECT_EQ(cv::countNonZero((top | bottom | left | right) != borderFrameMask(size, 2)), 0);
    EXPECT_EQ(cv::countNonZero(borderSideMask(size, 9, BORDER_LEFT)), 35);  // wider than the image
    EXPECT_EQ(cv::countNonZero(borderSideMask(size, 0, BORDER_BOTTOM)), 0);
    EXPECT_STREQ(borderSideRegion(BORDER_BOTTOM), "border bottom");
}

// The cropped table's frame: the crop's 8 px frame less the pixels without GT and those whose
// match x - d leaves the crop (x < d), and each side's band of it.
TEST(ErrorRegions, CroppedFrameMaskKeepsTheMatchableFramePixels)
{
    cv::Mat gt(20, 30, CV_32F, cv::Scalar(5));
    gt.at<float>(0, 10) = 0;  // no GT
    const cv::Mat frame = croppedFrameMask(gt, 8);
    EXPECT_EQ(cv::countNonZero(frame), 25 * 20 - 14 * 4 - 1);  // x >= 5, less the 14x4 centre
    EXPECT_EQ(cv::countNonZero(frame.colRange(0, 5)), 0);
    EXPECT_EQ(frame.at<uchar>(0, 10), 0);
    EXPECT_EQ(frame.at<uchar>(10, 12), 0);  // the centre
    EXPECT_EQ(cv::countNonZero(croppedFrameMask(gt, 8, BORDER_TOP)), 25 * 8 - 1);
    EXPECT_EQ(cv::countNonZero(croppedFrameMask(gt, 8, BORDER_LEFT)), 3 * 20);
    cv::Mat sides = croppedFrameMask(gt, 8, BORDER_TOP) | croppedFrameMask(gt, 8, BORDER_BOTTOM) |
                    croppedFrameMask(gt, 8, BORDER_LEFT) | croppedFrameMask(gt, 8, BORDER_RIGHT);
    EXPECT_EQ(cv::countNonZero(sides != frame), 0);
}

TEST(ErrorRegions, FrameAndUnmatchableColumnsPartitionThePixels)
{
    const cv::Mat gt(20, 30, CV_32F, cv::Scalar(5));
    EXPECT_EQ(cv::countNonZero(borderFrameMask(gt.size(), 8)), 30 * 20 - 14 * 4);
    const cv::Mat unmatchable = unmatchableMask(gt);
    EXPECT_EQ(cv::countNonZero(unmatchable), 5 * 20);
    EXPECT_EQ(cv::countNonZero(unmatchable.colRange(0, 5)), 5 * 20);
    const std::vector<ErrorRegion> r =
        errorRegions(gt, cv::Mat(), cv::Mat(gt.size(), CV_8UC1, cv::Scalar(0)));
    ASSERT_EQ(r.size(), 8u);  // no occlusion mask: no "occluded"
    EXPECT_EQ(r[0].name, "interior");
    EXPECT_EQ(r[1].name, "border");
    EXPECT_EQ(r[2].name, "unmatchable");
    EXPECT_EQ(r[3].name, "textureless");
    // The border by side: matchable pixels (x >= 5) within 8 px of each edge, corners in two.
    EXPECT_EQ(r[4].name, "border top");
    EXPECT_EQ(r[5].name, "border bottom");
    EXPECT_EQ(r[6].name, "border left");
    EXPECT_EQ(r[7].name, "border right");
    EXPECT_EQ(cv::countNonZero(r[4].mask), 25 * 8);
    EXPECT_EQ(cv::countNonZero(r[4].mask.rowRange(0, 8)), 25 * 8);
    EXPECT_EQ(cv::countNonZero(r[5].mask.rowRange(12, 20)), 25 * 8);
    EXPECT_EQ(cv::countNonZero(r[6].mask), 3 * 20);  // columns 5..7
    EXPECT_EQ(cv::countNonZero(r[7].mask.colRange(22, 30)), 8 * 20);
    EXPECT_EQ(cv::countNonZero(r[7].mask), 8 * 20);
    EXPECT_EQ(cv::countNonZero((r[4].mask | r[5].mask | r[6].mask | r[7].mask) != r[1].mask), 0);
    EXPECT_EQ(cv::countNonZero(r[0].mask), 14 * 4);
    EXPECT_EQ(cv::countNonZero(r[1].mask), 30 * 20 - 14 * 4 - 5 * 20);
    EXPECT_EQ(cv::countNonZero(r[0].mask & r[1].mask), 0);
    EXPECT_EQ(cv::countNonZero(r[2].mask & (r[0].mask | r[1].mask)), 0);
    EXPECT_EQ(cv::countNonZero(r[3].mask),
              30 * 20 - 5 * 20);  // a flat image, matchable pixels only
    cv::Mat noGT = gt.clone();
    noGT.colRange(0, 3).setTo(0);  // pixels without GT are in no region
    EXPECT_EQ(cv::countNonZero(unmatchableMask(noGT)), 2 * 20);
}

// A foreground bar (disparity 6, left columns 10..14) over a background at 2: in the right view
// the bar covers columns 4..8, which hides the background seen at left columns 6..9.
TEST(ErrorRegions, OcclusionFromRightGTFindsTheHiddenBackground)
{
    cv::Mat gt(3, 30, CV_32F, cv::Scalar(2)), gtRight(3, 30, CV_32F, cv::Scalar(2));
    gt.colRange(10, 15).setTo(6);
    gtRight.colRange(4, 9).setTo(6);
    cv::Mat occ = occlusionFromRightGT(gt, gtRight);
    for (int x = 0; x < 30; ++x)
        EXPECT_EQ(occ.at<uchar>(1, x), x >= 6 && x <= 9 ? 255 : 0) << "x " << x;
    gtRight.at<float>(1, 5) = 0;  // no right GT at the match of x = 7: not called occluded
    occ = occlusionFromRightGT(gt, gtRight);
    EXPECT_EQ(occ.at<uchar>(1, 7), 0);
    EXPECT_EQ(occ.at<uchar>(0, 7), 255);
    // The breakdown keeps the occluded pixels that are matchable (x >= d).
    const std::vector<ErrorRegion> r =
        errorRegions(gt, occ, cv::Mat(gt.size(), CV_8UC1, cv::Scalar(0)), 1);
    ASSERT_EQ(r[3].name, "occluded");
    EXPECT_EQ(cv::countNonZero(r[3].mask), cv::countNonZero(occ));
    cv::Mat wide(gt.size(), CV_8UC1,
                 cv::Scalar(255));  // every pixel "occluded": x < d ones dropped
    EXPECT_EQ(cv::countNonZero(errorRegions(gt, wide, wide, 1)[3].mask), 3 * 28);
}

// Scharstein & Szeliski's rule: mean squared horizontal gradient over 3x3 below 4. A ramp of 1
// level per pixel has gradient 1 (textureless), one of 3 levels has 9 (textured).
TEST(ErrorRegions, TexturelessIsTheLowGradientRule)
{
    cv::Mat slow(9, 20, CV_8UC1), steep(9, 20, CV_8UC1);
    for (int x = 0; x < 20; ++x)
    {
        slow.col(x).setTo(100 + x);
        steep.col(x).setTo(100 + 3 * x);
    }
    EXPECT_EQ(cv::countNonZero(texturelessMask(slow)), 9 * 20);
    EXPECT_EQ(cv::countNonZero(texturelessMask(steep)), 0);
    cv::Mat bgr;
    cv::cvtColor(steep, bgr, cv::COLOR_GRAY2BGR);  // colour images are judged on their gray level
    EXPECT_EQ(cv::countNonZero(texturelessMask(bgr)), 0);
    cv::Mat rows = steep.t();  // a vertical ramp has no horizontal gradient
    EXPECT_EQ(cv::countNonZero(texturelessMask(rows)), rows.rows * rows.cols);
}

// Where "occluded" comes from: the data's mask, else the right GT, else a non-occlusion mask.
TEST(ErrorRegions, SceneOcclusionSourcesInOrder)
{
    SceneData d;
    d.gt = cv::Mat(3, 30, CV_32F, cv::Scalar(2));
    d.gt.colRange(10, 15).setTo(6);
    std::string source;
    EXPECT_TRUE(sceneOcclusion(d, source).empty());
    EXPECT_EQ(source, "none");
    d.noc = cv::Mat(d.gt.size(), CV_8UC1, cv::Scalar(255));
    d.noc.col(20).setTo(0);
    EXPECT_EQ(cv::countNonZero(sceneOcclusion(d, source)), 3);
    EXPECT_EQ(source, "noc-mask");
    d.gtRight = cv::Mat(d.gt.size(), CV_32F, cv::Scalar(2));
    d.gtRight.colRange(4, 9).setTo(6);
    EXPECT_EQ(cv::countNonZero(sceneOcclusion(d, source)), 3 * 4);
    EXPECT_EQ(source, "lr-gt");
    d.occ = cv::Mat(d.gt.size(), CV_8UC1, cv::Scalar(0));
    d.occ.col(25).setTo(255);
    EXPECT_EQ(cv::countNonZero(sceneOcclusion(d, source) != d.occ), 0);
    EXPECT_EQ(source, "mask");
}

// An index.json whose ndisp_suggested is negative is an error naming the scene and the value
// (it fell back to 64 silently); a calib.txt's ndisp is read by the same strict parser.
TEST(Dataset, BadNdispIsAnErrorWithAMessage)
{
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / "opencv_dt_bad_ndisp";
    fs::create_directories(dir);
    for (const char* value : { "-5", "0", "\"64\"", "12.5", "5000" })
    {
        std::ofstream(dir / "index.json")
            << "[{\"dataset\": \"t\", \"scene\": \"s\", \"left\": \"l.png\", "
               "\"right\": \"r.png\", \"gt\": \"g.png\", \"ndisp_suggested\": "
            << value << "}]";
        try
        {
            listIndexScenes(dir.string());
            ADD_FAILURE() << "ndisp_suggested " << value << " accepted";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_NE(e.msg.find("t/s: ndisp_suggested " + std::string(value) +
                                 ": expected an integer in [1, 4094]"),
                      std::string::npos)
                << e.msg;
        }
    }
    std::ofstream(dir / "index.json")
        << "[{\"scene\": \"s\", \"ndisp_suggested\": 48}, {\"scene\": \"u\"}]";
    const std::vector<SceneInfo> ok = listIndexScenes(dir.string());
    ASSERT_EQ(ok.size(), 2u);
    EXPECT_EQ(ok[0].ndisp, 48);
    EXPECT_EQ(ok[1].ndisp, 0);  // absent: the tool's default range
    std::ofstream(dir / "calib.txt") << "cam0=[1 0 0]\r\nndisp=64\r\n";
    EXPECT_EQ(calibNdisp((dir / "calib.txt").string()), 64);
    std::ofstream(dir / "calib.txt") << "ndisp=6x4\n";
    EXPECT_THROW(calibNdisp((dir / "calib.txt").string()), cv::Exception);
    fs::remove_all(dir);
}

// The tool's breakdown on venus (StereoSGBM, fast): each region's numbers are the metrics over
// that region's mask, and the table prints them.
TEST(EvalTool, BreakdownMatchesTheRegionMasks)
{
    const std::vector<SceneInfo> scenes = listScenes(indexPath());
    const std::vector<Method> methods = { makeSGBMMethod(cv::StereoSGBM::MODE_SGBM_3WAY) };
    EvalOptions opt;
    opt.sceneFilter = { "venus" };
    opt.keepDisparities = true;
    const EvalResult res = evaluateDataset(scenes, methods, opt);
    ASSERT_EQ(res.scenes.size(), 1u);
    const SceneResult& r = res.scenes[0];
    const SceneData d = loadNamedScene(scenes, "venus");
    ASSERT_FALSE(d.gtRight.empty());  // venus has a right-view GT
    EXPECT_EQ(r.occlusionSource, "lr-gt");
    std::string source;
    const std::vector<ErrorRegion> want = errorRegions(d.gt, sceneOcclusion(d, source), d.left);
    ASSERT_EQ(r.breakdown.size(), want.size() + 1);  // + "all"
    EXPECT_EQ(r.breakdown[0].region, "all");
    int64_t partition = 0;
    for (size_t i = 0; i < want.size(); ++i)
    {
        const RegionResult& got = r.breakdown[i + 1];
        SCOPED_TRACE(want[i].name);
        EXPECT_EQ(got.region, want[i].name);
        const ErrorStats e = computeErrorStats(r.disparity, d.gt, want[i].mask);
        EXPECT_GT(e.count, 0);
        EXPECT_EQ(got.raw.count, e.count);
        EXPECT_DOUBLE_EQ(got.raw.bad2, e.bad2);
        EXPECT_DOUBLE_EQ(got.raw.d1, e.d1);
        if (i < 3) partition += e.count;
    }
    EXPECT_EQ(partition, r.breakdown[0].raw.count);  // interior + border + x < d = all
    const std::string table = breakdownTable(res);
    EXPECT_NE(table.find("| middlebury2001 | venus | sgbm3way | " + fmt2(r.breakdown[0].raw.bad2) +
                         " (100) | " + fmt2(r.breakdown[1].raw.bad2) + " ("),
              std::string::npos)
        << table;
    // The side table: the frame over the interior, of bad-2 and of D1, then the four sides.
    const RegionResult& interior = r.breakdown[1];
    const RegionResult& border = r.breakdown[2];
    ASSERT_EQ(interior.region, "interior");
    ASSERT_EQ(border.region, "border");
    EXPECT_NE(table.find("### The border frame by side"), std::string::npos);
    EXPECT_NE(table.find(cv::format("| %.2f | %.2f | ", border.raw.bad2 / interior.raw.bad2,
                                    border.raw.d1 / interior.raw.d1)),
              std::string::npos)
        << table;
}

// The cropped table on venus (StereoSGBM): the crop's frame pixels scored on the full image's
// map cut to the crop and on the method run on the cropped pair, the table prints both.
TEST(EvalTool, CroppedFrameScoresTheSamePixelsInBothRuns)
{
    const std::vector<SceneInfo> scenes = listScenes(indexPath());
    const Method sgbm = makeSGBMMethod(cv::StereoSGBM::MODE_SGBM_3WAY);
    EvalOptions opt;
    opt.sceneFilter = { "venus" };
    opt.keepDisparities = true;
    opt.cropMargin = 16;
    const EvalResult res = evaluateDataset(scenes, { sgbm }, opt);
    ASSERT_EQ(res.scenes.size(), 1u);
    const SceneResult& r = res.scenes[0];
    const SceneData d = loadNamedScene(scenes, "venus");
    const cv::Rect crop(16, 16, d.gt.cols - 32, d.gt.rows - 32);
    const cv::Mat gtCrop = d.gt(crop).clone(), mask = croppedFrameMask(gtCrop, 8);
    const ErrorStats full = computeErrorStats(r.disparity(crop).clone(), gtCrop, mask);
    const ErrorStats cropped = computeErrorStats(
        sgbm.run(d.left(crop).clone(), d.right(crop).clone(), r.ndisp), gtCrop, mask);
    const RegionResult* gotFull = breakdownRegion(r, "crop frame (full)");
    const RegionResult* gotCrop = breakdownRegion(r, "crop frame (crop)");
    ASSERT_TRUE(gotFull && gotCrop);
    EXPECT_EQ(gotFull->raw.count, cv::countNonZero(mask));
    EXPECT_EQ(gotCrop->raw.count, gotFull->raw.count);
    EXPECT_DOUBLE_EQ(gotFull->raw.bad2, full.bad2);
    EXPECT_DOUBLE_EQ(gotCrop->raw.bad2, cropped.bad2);
    EXPECT_NE(gotFull->raw.bad2, gotCrop->raw.bad2);  // SGBM's edges differ from its interior
    for (const char* side : { "crop top", "crop bottom", "crop left", "crop right" })
        EXPECT_TRUE(breakdownRegion(r, std::string(side) + " (crop)")) << side;
    const std::string table = croppedTable(res, 16);
    EXPECT_NE(table.find("| middlebury2001 | venus | sgbm3way | " + fmt2(full.bad2) + " → " +
                         fmt2(cropped.bad2) + " | "),
              std::string::npos)
        << table;
    // Without the option the breakdown has no cropped regions.
    opt.cropMargin = 0;
    EXPECT_FALSE(
        breakdownRegion(evaluateDataset(scenes, { sgbm }, opt).scenes[0], "crop frame (full)"));
}

// stereo_dt_eval --dt-params: names and values are parsed strictly (the message names the item
// and what is expected), the setters' own range checks apply, and the settings reach the matcher
// the row runs (its params line and its disparity map change).
TEST(EvalTool, DTParamsAreParsedCheckedAndApplied)
{
    const DTParams p = parseDTParams("alpha=0.25,medianSize=3,subpixel=0");
    ASSERT_EQ(p.size(), 3u);
    EXPECT_EQ(p[0], std::make_pair(std::string("alpha"), 0.25));
    EXPECT_EQ(p[1], std::make_pair(std::string("medianSize"), 3.0));
    EXPECT_EQ(p[2], std::make_pair(std::string("subpixel"), 0.0));
    EXPECT_EQ(formatDTParams(p), "alpha=0.25,medianSize=3,subpixel=0");
    const std::pair<const char*, const char*> bad[] = {
        { "foo=2", "'foo=2': expected name=value, name one of alpha, blockSize, disp12MaxDiff, "
                   "dtIterations, executionMode, fillSmoothing, fillSmoothingConfidence, "
                   "medianSize" },
        { "alpha", "'alpha': expected name=value" },
        { "alpha=", "'alpha=': expected a finite number" },
        { "alpha=0.5x", "'alpha=0.5x': expected a finite number" },
        { "sigmaColor=nan", "'sigmaColor=nan': expected a finite number" },
        { "blockSize=7.5", "'blockSize=7.5': expected a finite integer" },
        { "medianSize=1e12", "'medianSize=1e12': expected a finite integer" },
    };
    for (const auto& b : bad)
    {
        try
        {
            parseDTParams(b.first);
            ADD_FAILURE() << b.first << " accepted";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_NE(e.msg.find(b.second), std::string::npos) << e.msg;
        }
    }
    // Parsed but out of the setter's range: the setter's message, when the row is made.
    EXPECT_THROW(makeDTMethod("dt", "", parseDTParams("alpha=2")), cv::Exception);
    EXPECT_THROW(makeDTMethod("dt", "", parseDTParams("executionMode=3")), cv::Exception);

    const Method def = makeDTMethod("dt", "");
    const Method set =
        makeDTMethod("dt", "", parseDTParams("medianSize=0,blockSize=3,executionMode=1"));
    EXPECT_NE(def.params.find("StereoDTMatcher defaults"), std::string::npos) << def.params;
    EXPECT_NE(set.params.find("blockSize 3"), std::string::npos) << set.params;
    EXPECT_NE(set.params.find("median 0"), std::string::npos) << set.params;
    const std::vector<SceneInfo> scenes = listScenes(indexPath());
    auto tsukuba = std::find_if(scenes.begin(), scenes.end(),
                                [](const SceneInfo& s) { return s.scene == "tsukuba"; });
    ASSERT_NE(tsukuba, scenes.end());
    const SceneData d = loadScene(*tsukuba);
    cv::Mat a = def.run(d.left, d.right, tsukuba->ndisp);
    cv::Mat b = set.run(d.left, d.right, tsukuba->ndisp);
    cv::Mat again = def.run(d.left, d.right, tsukuba->ndisp);
    for (cv::Mat* m : { &a, &b, &again }) cv::patchNaNs(*m, -1.0);  // invalid pixels compare
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(cv::norm(a, again, cv::NORM_INF), 0.0);  // deterministic, so the change is real
    EXPECT_GT(cv::countNonZero(a != b), a.total() / 100);
}
