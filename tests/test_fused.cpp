// SPDX-License-Identifier: Apache-2.0
// The fused kernels (cl/dt_fused.cl: cost + DT + WTA) against the simple stages: the C++
// reference on random inputs of awkward sizes and ranges, in every work-group shape (the GPU
// shapes run on the CPU device too), and the simple OpenCL pipeline on real pairs.
//
// Tolerance: none with float storage. The fused kernels perform per cell the operations of the
// simple kernels in the same order with contraction off, and the WTA picks the same first
// minimum, so the disparities are bit-identical; any difference is a bug, not rounding.
// Half storage rounds the stored volume, so it is held to agreement rates instead.
#include "fused_traffic.hpp"  // perf/
#include "pipeline_cases.hpp"
#include "scenes.hpp"
#include "stage_cases.hpp"
#include "stages/fused.hpp"
#include "test_common.hpp"

#include <opencv2/imgproc.hpp>

#include <cstdlib>

using namespace cv;
using namespace cv::dt;
using dttest::StageCase;

namespace {

struct Inputs
{
    Mat left, right, censusLeft, censusRight, wHor, wVert;
    Mat storage[2];
};

// Random images and random weights in [0, 1] (random images alone would give weights near 0,
// leaving little for the aggregation to do).
Inputs makeInputs(const StageCase& c, uint64_t seed)
{
    Inputs in;
    in.left = dttest::caseImage(c, seed, in.storage[0]);
    in.right = dttest::caseImage(c, seed + 1, in.storage[1]);
    Mat gl, gr;
    stages::grayscale(in.left, gl);
    stages::grayscale(in.right, gr);
    stages::census(gl, 7, in.censusLeft);
    stages::census(gr, 7, in.censusRight);
    in.wHor.create(c.size, CV_32F);
    in.wVert.create(c.size, CV_32F);
    RNG(seed + 2).fill(in.wHor, RNG::UNIFORM, 0.0f, 1.0f);
    RNG(seed + 3).fill(in.wVert, RNG::UNIFORM, 0.0f, 1.0f);
    return in;
}

// The parameters costAggregateWta takes: window 7, alpha 0.43.
PipelineParams aggregateParams(const stages::DisparityRange& range, int iterations, bool subpixel)
{
    PipelineParams p{};
    p.range = range;
    p.censusWindow = 7;
    p.alpha = 0.43f;
    p.dtIterations = iterations;
    p.subpixel = subpixel;
    return p;
}

Mat referenceDisparity(const Inputs& in, const stages::DisparityRange& range, int iterations,
                       bool subpixel)
{
    stages::FusedScratch<Mat> scratch;
    Mat disp;
    stages::costAggregateWta(in.left, in.right, in.censusLeft, in.censusRight, in.wHor, in.wVert,
                             aggregateParams(range, iterations, subpixel), scratch, disp);
    return disp;
}

Mat fusedDisparity(const Inputs& in, const stages::DisparityRange& range, int iterations,
                   bool subpixel, const dt::ocl::FusedTuning& tuning, Mat* peakRatio = nullptr)
{
    UMat l = in.left.getUMat(ACCESS_READ), r = in.right.getUMat(ACCESS_READ);
    UMat cl = in.censusLeft.getUMat(ACCESS_READ), cr = in.censusRight.getUMat(ACCESS_READ);
    UMat wh = in.wHor.getUMat(ACCESS_READ), wv = in.wVert.getUMat(ACCESS_READ), disp, ratio;
    stages::FusedScratch<UMat> scratch;
    stages::costAggregateWta(l, r, cl, cr, wh, wv, aggregateParams(range, iterations, subpixel),
                             stages::fusedPlan(tuning, in.left.size(), range), scratch, disp,
                             peakRatio ? &ratio : nullptr);
    if (peakRatio) *peakRatio = ratio.getMat(ACCESS_READ).clone();
    return disp.getMat(ACCESS_READ).clone();
}

dt::ocl::FusedTuning tuning(int vec, int lwsK, bool half = false, bool columnLocal = false,
                            int prefetchRows = 0)
{
    dt::ocl::FusedTuning t;
    t.vec = vec;
    t.lwsK = lwsK;
    t.halfStorage = half;
    t.columnLocal = columnLocal;
    t.prefetchRows = prefetchRows;
    return t;
}

// The device's own choice (where it counts the census bits with vpopcntw, also without it), the
// GPU shape (one disparity per work-item, 64 per column), and shapes where groups do not divide
// the range or a work-item owns several groups; two of them keep dt_vertical_wta's columns in
// local memory and two prefetch rows ahead (as the CPU's own choice does).
// (Float storage: the exact comparisons; half storage has its own tests.)
std::vector<dt::ocl::FusedTuning> allTunings(int numDisparities)
{
    dt::ocl::FusedTuning own = dt::ocl::fusedTuning(cv::ocl::Device::getDefault(), numDisparities);
    own.halfStorage = false;
    std::vector<dt::ocl::FusedTuning> shapes = { own, tuning(1, 64), tuning(4, 4, false, true),
                                                 tuning(16, 1, false, false, 3),
                                                 tuning(8, 2, false, true, 5) };
    if (own.vpopcntw)
    {
        shapes.push_back(own);
        shapes.back().vpopcntw = false;  // the bit-parallel count of the wide path
    }
    return shapes;
}

std::string describe(const dt::ocl::FusedTuning& t)
{
    return cv::format("vec %d lwsK %d half %d local %d hconv %d wide %d vpopcnt %d", t.vec, t.lwsK,
                      int(t.halfStorage), int(t.columnLocal), int(t.halfConvert), int(t.wideCost),
                      int(t.vpopcntw));
}

double agreeing(const Mat& a, const Mat& b, float tol)
{
    Mat diff;
    absdiff(a, b, diff);
    return double(countNonZero(diff <= tol)) / double(a.total());
}

}  // namespace

class FusedStage : public dttest::OclStageTest, public ::testing::WithParamInterface<StageCase>
{};
using FusedOcl = dttest::OclStageTest;

TEST_P(FusedStage, IdenticalToReferenceInEveryShape)
{
    const StageCase c = GetParam();
    const Inputs in = makeInputs(c, 40);
    const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    // Every shape on the small cases; on the large (slow) ones the device's own and the GPU
    // shape, and the second iteration with the device's own only. Integer disparities with the
    // device's shape: each further combination is one more program to build.
    const bool big = c.size.area() > 100000;
    const std::vector<dt::ocl::FusedTuning> shapes = allTunings(c.numDisparities);
    for (int iterations : { 1, 2 })
        for (bool subpixel : { true, false })
        {
            if (big && !subpixel) continue;
            const Mat ref = referenceDisparity(in, range, iterations, subpixel);
            const size_t n = !subpixel || (big && iterations > 1) ? 1 : big ? 2 : shapes.size();
            for (size_t i = 0; i < n; ++i)
                EXPECT_EQ(dttest::maxAbsDiff(
                              ref, fusedDisparity(in, range, iterations, subpixel, shapes[i])),
                          0)
                    << c << " it " << iterations << " subpixel " << subpixel << " "
                    << describe(shapes[i]);
        }
}

INSTANTIATE_TEST_SUITE_P(AwkwardSizes, FusedStage, ::testing::ValuesIn(dttest::stageCases()));

// The WTA's confidence (CONFIDENCE): the reference's peak ratio in every shape (float storage),
// with the disparities unchanged.
TEST_P(FusedStage, PeakRatioIdenticalToReferenceInEveryShape)
{
    const StageCase c = GetParam();
    if (c.size.area() > 100000) return;  // the slow cases: the real pairs cover large sizes
    const Inputs in = makeInputs(c, 41);
    const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    stages::FusedScratch<Mat> refScratch;
    Mat refDisp, refRatio;
    stages::costAggregateWta(in.left, in.right, in.censusLeft, in.censusRight, in.wHor, in.wVert,
                             aggregateParams(range, 1, true), refScratch, refDisp, &refRatio);
    std::vector<dt::ocl::FusedTuning> shapes = allTunings(c.numDisparities);
    // VEC 2 with one work-item: a lane's disparities 2 apart, where the runner-up keeps its
    // second walk over the cells (RUNNER_UP_LANES of cl/dt_fused.cl)
    shapes.push_back(tuning(2, 1, false, true));
    for (size_t i = 0; i < shapes.size(); ++i)
    {
        Mat ratio;
        EXPECT_EQ(
            dttest::maxAbsDiff(refDisp, fusedDisparity(in, range, 1, true, shapes[i], &ratio)), 0)
            << c << " " << describe(shapes[i]);
        EXPECT_EQ(dttest::maxAbsDiff(refRatio, ratio), 0) << c << " " << describe(shapes[i]);
    }
}

TEST_F(FusedOcl, TiesGoToTheSmallestDisparityInEveryShape)
{
    // Constant images tie every disparity; two-level images tie many: the WTA's order of
    // reduction must still pick the first minimum, like wta.cl (random costs almost never tie).
    const StageCase c{ { 61, 17 }, -3, 20, 3, false };
    const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    for (int levels : { 1, 2 })
    {
        Inputs in = makeInputs(c, 70);
        for (Mat* img : { &in.left, &in.right })
        {
            Mat noise(c.size, CV_8UC1);
            RNG(levels + (img == &in.right ? 10 : 0)).fill(noise, RNG::UNIFORM, 0, levels);
            cvtColor(noise * 200, *img, COLOR_GRAY2BGR);
        }
        Mat gl, gr;
        stages::grayscale(in.left, gl);
        stages::grayscale(in.right, gr);
        stages::census(gl, 7, in.censusLeft);
        stages::census(gr, 7, in.censusRight);
        const Mat ref = referenceDisparity(in, range, 1, true);
        for (const dt::ocl::FusedTuning& t : allTunings(c.numDisparities))
            EXPECT_EQ(dttest::maxAbsDiff(ref, fusedDisparity(in, range, 1, true, t)), 0)
                << levels << " levels, " << describe(t);
        if (levels == 1)  // every valid disparity ties: the smallest valid one wins
            for (int x = 0; x < c.size.width; ++x)
                EXPECT_EQ(ref.at<float>(3, x),
                          float(std::max(range.minDisparity, x - (c.size.width - 1))));
    }
}

TEST_F(FusedOcl, TinyImagesIdenticalToReferenceInEveryShape)
{
    // One or two columns or rows, and ranges wider than the image (slices with no match at all):
    // the wide path's second group, the packed rows' padding and the border selects at their
    // smallest. One range size, so that every shape builds its programs once.
    for (const StageCase& c :
         { StageCase{ { 1, 1 }, 0, 17, 3, false }, StageCase{ { 2, 3 }, -2, 17, 1, false },
           StageCase{ { 3, 2 }, 0, 17, 3, false }, StageCase{ { 5, 1 }, -9, 17, 3, false } })
    {
        const Inputs in = makeInputs(c, 90);
        const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
        const Mat ref = referenceDisparity(in, range, 1, true);
        for (const dt::ocl::FusedTuning& t : allTunings(c.numDisparities))
            EXPECT_EQ(dttest::maxAbsDiff(ref, fusedDisparity(in, range, 1, true, t)), 0)
                << c << " " << describe(t);
    }
}

TEST_F(FusedOcl, ColumnsTooTallForTwoInLocalMemory)
{
    // With one work-item per column and the column in local memory, dt_vertical_wta_pipelined
    // keeps two columns there; where only one fits, dt_vertical_wta runs instead: a column of
    // 64 float cells a row, rows between half and all of the local memory's.
    const cv::ocl::Device& dev = cv::ocl::Device::getDefault();
    const int rows = int(dev.localMemSize() / (64 * 4) * 3 / 4);
    const StageCase c{ { 7, rows }, -1, 64, 3, false };
    dt::ocl::FusedTuning t = tuning(16, 1, false, true, 4);
    ASSERT_TRUE(dt::ocl::columnInLocal(t, dev, rows, 64));
    ASSERT_GT(2 * size_t(rows) * 64 * 4, dev.localMemSize());
    ASSERT_FALSE(dt::ocl::pipelinedColumns(t, dev, rows, 64));
    const Inputs in = makeInputs(c, 97);
    const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    EXPECT_EQ(dttest::maxAbsDiff(referenceDisparity(in, range, 1, true),
                                 fusedDisparity(in, range, 1, true, t)),
              0);
}

TEST_F(FusedOcl, HalfStorageStaysCloseToReference)
{
    const StageCase c{ { 631, 479 }, -5, 64, 3, false };
    const Inputs in = makeInputs(c, 50);
    const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    const Mat ref = referenceDisparity(in, range, 1, true);
    for (const dt::ocl::FusedTuning& t : { tuning(16, 1, true), tuning(1, 64, true) })
    {
        const Mat half = fusedDisparity(in, range, 1, true, t);
        // Measured on PoCL: ~99% within 0.5 px; random costs have many near-ties, so this is a
        // worst case for rounding (the bundled scenes are in docs/results.md).
        EXPECT_GE(agreeing(ref, half, 0.5f), 0.95) << describe(t);
        EXPECT_LT(agreeing(ref, half, 0.0f), 1.0) << describe(t) << ": the volume was not rounded";
    }
}

TEST_F(FusedOcl, WholeVectorHalfConversionIdenticalToVloadHalf)
{
    // halfConvert (clang's __fp16 vectors, the CPU default) must round exactly as
    // vload_halfN / vstore_halfN: identical disparities, in global and in local memory (the
    // column of dt_vertical_wta) and in the stored passes of a second iteration.
    const StageCase c{ { 203, 61 }, -4, 37, 3, false };
    const Inputs in = makeInputs(c, 60);
    const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    for (dt::ocl::FusedTuning t :
         { tuning(16, 1, true, true, 4), tuning(8, 2, true), tuning(4, 4, true, true) })
        for (int iterations : { 1, 2 })
        {
            t.halfConvert = false;
            const Mat vload = fusedDisparity(in, range, iterations, true, t);
            t.halfConvert = true;
            const Mat whole = fusedDisparity(in, range, iterations, true, t);
            EXPECT_EQ(dttest::maxAbsDiff(vload, whole), 0) << describe(t) << " it " << iterations;
        }
}

TEST_F(FusedOcl, MirroredPairFromTheSamePackedViewsInEveryShape)
{
    // costAggregateWtaMirrored (the right view from the left view's packed images) against the
    // reference on the flipped pair with flipped census: identical, in every shape; the weights
    // are the mirrored view's own.
    const StageCase c{ { 83, 29 }, -6, 41, 3, false };
    const Inputs in = makeInputs(c, 80);
    const stages::DisparityRange range{ c.minDisparity, c.numDisparities };
    Inputs flipped;
    flip(in.right, flipped.left, 1);
    flip(in.left, flipped.right, 1);
    flip(in.censusRight, flipped.censusLeft, 1);
    flip(in.censusLeft, flipped.censusRight, 1);
    Mat wh(c.size, CV_32F), wv(c.size, CV_32F);
    RNG(81).fill(wh, RNG::UNIFORM, 0.0f, 1.0f);
    RNG(82).fill(wv, RNG::UNIFORM, 0.0f, 1.0f);
    flipped.wHor = wh;
    flipped.wVert = wv;
    const Mat ref = referenceDisparity(flipped, range, 1, true);
    UMat l = in.left.getUMat(ACCESS_READ), r = in.right.getUMat(ACCESS_READ);
    UMat cl = in.censusLeft.getUMat(ACCESS_READ), cr = in.censusRight.getUMat(ACCESS_READ);
    UMat whl = in.wHor.getUMat(ACCESS_READ), wvl = in.wVert.getUMat(ACCESS_READ);
    UMat whr = wh.getUMat(ACCESS_READ), wvr = wv.getUMat(ACCESS_READ), dl, dr;
    for (const dt::ocl::FusedTuning& t : allTunings(c.numDisparities))
    {
        stages::FusedScratch<UMat> scratch;
        const stages::FusedPlan plan = stages::fusedPlan(t, c.size, range);
        stages::costAggregateWta(l, r, cl, cr, whl, wvl, aggregateParams(range, 1, true), plan,
                                 scratch, dl);
        stages::costAggregateWtaMirrored(3, whr, wvr, aggregateParams(range, 1, true), plan,
                                         scratch, dr);
        EXPECT_EQ(dttest::maxAbsDiff(ref, dr.getMat(ACCESS_READ)), 0) << describe(t);
        EXPECT_EQ(
            dttest::maxAbsDiff(referenceDisparity(in, range, 1, true), dl.getMat(ACCESS_READ)), 0)
            << describe(t) << ": the left view";
    }
    // Without a costAggregateWta call of the same shape first: a clear error.
    stages::FusedScratch<UMat> fresh;
    try
    {
        stages::costAggregateWtaMirrored(3, whr, wvr, aggregateParams(range, 1, true),
                                         stages::fusedPlan(c.size, range), fresh, dr);
        ADD_FAILURE() << "no exception";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("costAggregateWta call"), std::string::npos) << e.msg;
    }
}

TEST_F(FusedOcl, SameAsSimpleKernelsOnRealPairs)
{
    // Float storage (forced through the documented override): identical to the simple kernels.
    // The default, half storage: close, by the rates measured on PoCL with a margin. The rounded
    // costs move almost every subpixel value a little (few are bit-identical), 0.03-0.15 % of
    // the pixels by more than 1/16 px, ~0.01 % by more than 1 px.
    for (const auto& id :
         { std::make_pair("middlebury2001", "tsukuba"), std::make_pair("kitti2015", "000046_10") })
    {
        dttest::Scene s = dttest::loadScene(id.first, id.second);
        if (s.left.cols > 640)  // the KITTI pair, halved: the test stays fast
        {
            resize(s.left, s.left, Size(), 0.5, 0.5, INTER_AREA);
            resize(s.right, s.right, Size(), 0.5, 0.5, INTER_AREA);
            s.ndisp /= 2;
        }
        PipelineParams p = dttest::frameParams(s.ndisp);
        UMat l = s.left.getUMat(ACCESS_READ), r = s.right.getUMat(ACCESS_READ);
        Buffers<UMat> simpleBuf, fusedBuf;
        p.fused = false;
        const Mat simple = frameDisparity(l, r, p, simpleBuf).getMat(ACCESS_READ).clone();
        p.fused = true;
        ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "half=0", 1), 0);
        const Mat fused = frameDisparity(l, r, p, fusedBuf).getMat(ACCESS_READ).clone();
        ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
        EXPECT_EQ(dttest::maxAbsDiff(simple, fused), 0) << id.second;
        EXPECT_TRUE(simpleBuf.fused.volume.empty() && fusedBuf.fused.volume.type() == CV_32F);
        const Mat half = frameDisparity(l, r, p, fusedBuf).getMat(ACCESS_READ).clone();
        EXPECT_EQ(fusedBuf.fused.volume.type(), CV_16S);  // half floats
        EXPECT_GE(agreeing(simple, half, 1.0f / 16), 0.995) << id.second;
        EXPECT_GE(agreeing(simple, half, 1.0f), 0.999) << id.second;
        EXPECT_LT(agreeing(simple, half, 0.0f), 1.0) << id.second << ": not half storage?";
        std::cout << "[          ] " << id.second
                  << ", half storage: " << 100 * agreeing(simple, half, 1.0f / 16)
                  << "% within 1/16 px, " << 100 * agreeing(simple, half, 1.0f)
                  << "% within 1 px\n";
    }
}

TEST_F(FusedOcl, BadTuningAndIterationsThrow)
{
    const StageCase c{ { 37, 23 }, 0, 7, 3, false };
    const Inputs in = makeInputs(c, 60);
    stages::DisparityRange range;
    range.numDisparities = 7;
    EXPECT_THROW(fusedDisparity(in, range, 1, true, tuning(3, 1)), cv::Exception);
    EXPECT_THROW(fusedDisparity(in, range, 1, true, tuning(4, 6)), cv::Exception);
    EXPECT_THROW(fusedDisparity(in, range, 0, true, tuning(4, 1)), cv::Exception);
    try
    {
        dt::ocl::checkTuning(tuning(4, 0));
        ADD_FAILURE() << "lwsK 0 accepted";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("power of two"), std::string::npos) << e.msg;
    }
}

// A plan resolved for another size or range would pad and index the volume wrongly: refused.
TEST_F(FusedOcl, PlanOfAnotherSizeOrRangeThrows)
{
    const StageCase c{ { 37, 23 }, 0, 7, 3, false };
    const Inputs in = makeInputs(c, 61);
    UMat l = in.left.getUMat(ACCESS_READ), r = in.right.getUMat(ACCESS_READ);
    UMat cl = in.censusLeft.getUMat(ACCESS_READ), cr = in.censusRight.getUMat(ACCESS_READ);
    UMat wh = in.wHor.getUMat(ACCESS_READ), wv = in.wVert.getUMat(ACCESS_READ), disp;
    stages::DisparityRange range, shifted;
    range.numDisparities = 7;
    shifted.numDisparities = 7;
    shifted.minDisparity = 2;
    const stages::FusedPlan plans[] = { stages::fusedPlan(Size(36, 23), range),
                                        stages::fusedPlan(c.size, shifted) };
    for (const stages::FusedPlan& plan : plans)
    {
        stages::FusedScratch<UMat> scratch;
        try
        {
            stages::costAggregateWta(l, r, cl, cr, wh, wv, aggregateParams(range, 1, true), plan,
                                     scratch, disp);
            ADD_FAILURE() << "a plan for " << plan.size << " accepted";
        }
        catch (const cv::Exception& e)
        {
            EXPECT_NE(e.msg.find("the view is 37x23, disparities 0..6"), std::string::npos)
                << e.msg;
        }
    }
}

TEST_F(FusedOcl, TuningOverrideFromTheEnvironment)
{
    const cv::ocl::Device& dev = cv::ocl::Device::getDefault();
    ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "vec=2,lwsk=8,half=1,pixvec=4,local=0", 1), 0);
    const dt::ocl::FusedTuning t = dt::ocl::fusedTuning(dev, 64);
    EXPECT_EQ(t.pixelVec, 4);
    EXPECT_EQ(t.vec, 2);
    EXPECT_EQ(t.lwsK, 8);
    EXPECT_TRUE(t.halfStorage);
    EXPECT_FALSE(t.columnLocal);
    ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "local=1", 1), 0);
    EXPECT_TRUE(dt::ocl::fusedTuning(dev, 64).columnLocal);
    ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "prefetch=7,lws=32,hconv=0", 1), 0);
    EXPECT_EQ(dt::ocl::fusedTuning(dev, 64).prefetchRows, 7);
    EXPECT_EQ(dt::ocl::fusedTuning(dev, 64).localWidth, 32);
    EXPECT_FALSE(dt::ocl::fusedTuning(dev, 64).halfConvert);
    ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "prefetch=-1", 1), 0);
    EXPECT_THROW(dt::ocl::fusedTuning(dev, 64), cv::Exception);
    ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "vec=2,lanes=8", 1), 0);
    EXPECT_THROW(dt::ocl::fusedTuning(dev, 64), cv::Exception);
    ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
    const dt::ocl::FusedTuning d = dt::ocl::fusedTuning(dev, 64);
    EXPECT_TRUE(d.halfStorage);  // the default (tuning.hpp says why)
    // CPUs get whole SIMD registers and no work-group reduction, GPUs coalesced single lanes;
    // vpopcntw only where the host CPU has it.
    if (dev.type() & cv::ocl::Device::TYPE_CPU)
        EXPECT_TRUE(d.vec >= 8 && d.lwsK == 1 && d.pixelVec == d.vec && d.columnLocal &&
                    d.localWidth == 16 && d.prefetchRows > 0 && d.halfConvert &&
                    d.vpopcntw == dt::ocl::hostHasBitalg());
    else
        EXPECT_TRUE(d.vec == 1 && d.lwsK == 64 && d.pixelVec == 1 && !d.columnLocal &&
                    d.localWidth == 0 && d.prefetchRows == 0 && !d.halfConvert && !d.vpopcntw);
    ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "vpopcnt=0", 1), 0);
    EXPECT_FALSE(dt::ocl::fusedTuning(dev, 64).vpopcntw);
    if (!dt::ocl::hostHasBitalg())
    {  // asked for on a CPU without it: a clear error instead of an illegal instruction
        ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", "vpopcnt=1", 1), 0);
        EXPECT_THROW(dt::ocl::fusedTuning(dev, 64), cv::Exception);
    }
    ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
}

TEST_F(FusedOcl, ColumnInLocalOnlyWhenItFits)
{
    const cv::ocl::Device& dev = cv::ocl::Device::getDefault();
    // A column of 64 float cells a row: 256 bytes a row.
    const int fitting = int(dev.localMemSize() / 256);
    EXPECT_TRUE(dt::ocl::columnInLocal(tuning(16, 1, false, true), dev, fitting, 64));
    EXPECT_FALSE(dt::ocl::columnInLocal(tuning(16, 1, false, true), dev, fitting + 1, 64));
    // The column holds float cells whatever the volume's (no conversions in the vertical passes).
    EXPECT_FALSE(dt::ocl::columnInLocal(tuning(16, 1, true, true), dev, fitting + 1, 64)) << "half";
    EXPECT_FALSE(dt::ocl::columnInLocal(tuning(16, 1, false, false), dev, 10, 64)) << "not asked";
    // With several work-items per column the kernel's own local arrays count too.
    EXPECT_FALSE(dt::ocl::columnInLocal(tuning(4, 4, false, true), dev, fitting, 64));
    // The pipelined vertical kernel (one work-item per column only) keeps two columns.
    EXPECT_TRUE(dt::ocl::pipelinedColumns(tuning(16, 1, false, true), dev, fitting / 2, 64));
    EXPECT_FALSE(dt::ocl::pipelinedColumns(tuning(16, 1, false, true), dev, fitting / 2 + 1, 64));
    EXPECT_FALSE(dt::ocl::pipelinedColumns(tuning(4, 4, false, true), dev, 10, 64)) << "lwsK 4";
    EXPECT_FALSE(dt::ocl::pipelinedColumns(tuning(16, 1, false, false), dev, 10, 64))
        << "not asked";
}

TEST(FusedTraffic, FusedMovesFewerVolumeBytesThanSimple)
{
    const Size s(100, 50);
    const double cells = 100.0 * 50;
    // One iteration: the simple kernels move the volume 10 times (write, 4 + 4, read), the fused
    // ones 6 times (write, read + write, read + write, read); padded to the vector width.
    EXPECT_EQ(stages::simpleTraffic(s, 3, 60, 1).volumeBytes, 10 * cells * 60 * 4);
    EXPECT_EQ(stages::fusedTraffic(s, 3, 60, 1, tuning(16, 1)).volumeBytes, 6 * cells * 64 * 4);
    EXPECT_EQ(stages::fusedTraffic(s, 3, 60, 1, tuning(1, 64, true)).volumeBytes,
              6 * cells * 60 * 2);
    // With the columns in local memory the top-bottom pass is not written back: 4 times.
    EXPECT_EQ(stages::fusedTraffic(s, 3, 60, 1, tuning(16, 1), true).volumeBytes,
              4 * cells * 64 * 4);
    // Each further iteration: 8 volume passes on both paths.
    EXPECT_EQ(stages::fusedTraffic(s, 3, 60, 3, tuning(1, 64)).volumeBytes,
              (6 + 16) * cells * 60 * 4);
    EXPECT_EQ(stages::simpleTraffic(s, 3, 60, 3).volumeBytes, (2 + 24) * cells * 60 * 4);
}

TEST(MirroredCensus, GivesTheCostsOfTheMirroredImages)
{
    // The right view reuses the left view's census, mirrored (pipeline.hpp): the cost volume of
    // (flip(R), flip(L)) from census(flip(.)) and from flip(census(.)) must be identical.
    for (int window : { 3, 7 })
    {
        Mat l = dttest::randomImage(Size(45, 19), CV_8UC3, 80),
            r = dttest::randomImage(Size(45, 19), CV_8UC3, 81);
        Mat fl, fr, gl, gr, gfl, gfr, cl, cr, cfl, cfr, mcl, mcr;
        flip(l, fl, 1);
        flip(r, fr, 1);
        stages::grayscale(l, gl);
        stages::grayscale(r, gr);
        stages::grayscale(fl, gfl);
        stages::grayscale(fr, gfr);
        stages::census(gl, window, cl);
        stages::census(gr, window, cr);
        stages::census(gfl, window, cfl);
        stages::census(gfr, window, cfr);
        flip(cl, mcl, 1);
        flip(cr, mcr, 1);
        EXPECT_GT(norm(mcl, cfl, NORM_INF), 0) << "the bits are permuted, not equal";
        stages::DisparityRange range;
        range.minDisparity = -2;
        range.numDisparities = 9;
        Mat direct, reused;
        stages::costVolume(fr, fl, cfr, cfl, window, range, 0.43f, direct);
        stages::costVolume(fr, fl, mcr, mcl, window, range, 0.43f, reused);
        EXPECT_EQ(dttest::maxAbsDiff(direct, reused), 0) << window;
    }
}

TEST_F(FusedOcl, CensusIdenticalInEveryPixelWidth)
{
    // The census' vector path (CPUs) and its one-pixel path (GPUs, border windows).
    Mat gray = dttest::randomImage(Size(71, 19), CV_8UC1, 95);
    for (int window : { 3, 5, 7 })
    {
        Mat ref;
        stages::census(gray, window, ref);
        for (const char* pixvec : { "pixvec=1", "pixvec=8", "pixvec=16" })
        {
            ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", pixvec, 1), 0);
            UMat out;
            stages::census(gray.getUMat(ACCESS_READ), window, out);
            EXPECT_EQ(norm(ref, out.getMat(ACCESS_READ), NORM_INF), 0) << window << " " << pixvec;
        }
        ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
    }
}

TEST_F(FusedOcl, GrayscaleAndEdgeWeightsIdenticalInEveryPixelWidth)
{
    // Their whole-vector paths (16 pixels, CPUs) and one-pixel paths (GPUs, row tails, the
    // first row and column of the edge weights), on ROIs of both channel counts: the grayscale
    // identical to the C++ reference, the edge weights identical to the one-pixel path (both
    // read the device's exp() table; the C++ reference's exp() may differ in the last bit,
    // test_edge_weights.cpp).
    for (int type : { CV_8UC3, CV_8UC1 })
    {
        Mat big = dttest::randomImage(Size(90, 30), type, 96);
        const Mat img = big(Rect(5, 3, 71, 19));
        Mat gray, whOne, wvOne;
        stages::grayscale(img, gray);
        for (const char* pixvec : { "pixvec=1", "pixvec=4", "pixvec=16" })
        {
            ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", pixvec, 1), 0);
            UMat ugray, uwh, uwv;
            stages::grayscale(img.getUMat(ACCESS_READ), ugray);
            stages::edgeWeights(img.getUMat(ACCESS_READ), 60.0f, 60.0f, uwh, uwv);
            EXPECT_EQ(norm(gray, ugray.getMat(ACCESS_READ), NORM_INF), 0) << type << " " << pixvec;
            if (whOne.empty())
            {
                uwh.copyTo(whOne);
                uwv.copyTo(wvOne);
                EXPECT_GT(countNonZero(whOne != 0.0f), 71 * 19 / 2) << "weights all 0?";
                continue;
            }
            EXPECT_EQ(dttest::maxAbsDiff(whOne, uwh.getMat(ACCESS_READ)), 0)
                << type << " " << pixvec;
            EXPECT_EQ(dttest::maxAbsDiff(wvOne, uwv.getMat(ACCESS_READ)), 0)
                << type << " " << pixvec;
        }
        ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
    }
}

TEST_F(FusedOcl, MedianIdenticalInEveryPixelWidth)
{
    // The median's vector path (PIX_VEC pixels per work-item, CPUs) and its one-pixel path
    // (GPUs, and windows at the border) against the C++ insertion sort, invalid pixels included.
    Mat d(29, 67, CV_32F);
    RNG(90).fill(d, RNG::UNIFORM, -3.0f, 20.0f);  // below -2.5: invalid for minDisparity -2
    stages::DisparityRange range;
    range.minDisparity = -2;
    range.numDisparities = 22;
    for (int ksize : { 3, 5 })
    {
        Mat ref;
        stages::medianFilter(d, ksize, range, ref);
        for (const char* pixvec : { "pixvec=1", "pixvec=4", "pixvec=16" })
        {
            ASSERT_EQ(setenv("OPENCV_DT_FUSED_TUNING", pixvec, 1), 0);
            UMat out;
            stages::medianFilter(d.getUMat(ACCESS_READ), ksize, range, out);
            EXPECT_EQ(dttest::maxAbsDiff(ref, out.getMat(ACCESS_READ)), 0)
                << ksize << " " << pixvec;
        }
        ASSERT_EQ(unsetenv("OPENCV_DT_FUSED_TUNING"), 0);
    }
}
