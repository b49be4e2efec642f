// SPDX-License-Identifier: Apache-2.0
// StereoDTMatcher with learned edge weights: loading through the matcher's API, parameters the
// file carries, save/load of the model path, failed loads, and a real pair end to end.
#include "edge_cnn_cases.hpp"
#include "scenes.hpp"
#include "test_common.hpp"

#include <cstdio>
#include <fstream>

using namespace cv;
using namespace cv::dt;

namespace {

std::string writeModel(const std::string& name, uint64_t seed)
{
    const std::string path = std::string(OPENCV_DT_BINARY_DIR) + "/" + name;
    dttest::writeSafetensors(path, dttest::randomEdgeCnn({ 4, 6, 8 }, { 1, 2, 1 }, seed),
                             dttest::edgeCnnMetadata());
    return path;
}

}  // namespace

TEST(ApiWeights, LoadAdoptsFileParametersAndRoundTrips)
{
    const std::string path = writeModel("matcher_weights.safetensors", 3);
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(32, path);
    EXPECT_DOUBLE_EQ(m->getAlpha(), 0.3);  // the file's "alpha"
    EXPECT_NE(m->getWeightsInfo().find("test-hed"), std::string::npos) << m->getWeightsInfo();
    EXPECT_NE(m->getWeightsInfo().find(path), std::string::npos) << m->getWeightsInfo();

    const std::string yml = std::string(OPENCV_DT_BINARY_DIR) + "/matcher_weights.yml";
    m->setAlpha(0.5);  // explicit values override the file's on load
    m->save(yml);
    Ptr<StereoDTMatcher> loaded = Algorithm::load<StereoDTMatcher>(yml);
    EXPECT_EQ(loaded->getWeightsInfo(), m->getWeightsInfo());
    EXPECT_DOUBLE_EQ(loaded->getAlpha(), 0.5);

    m->setWeights(String());
    EXPECT_EQ(m->getWeightsInfo().rfind("classical", 0), 0u);
    std::remove(yml.c_str());
}

TEST(ApiWeights, FailedLoadsLeaveTheMatcherAsItWas)
{
    const std::string path = writeModel("matcher_weights2.safetensors", 4);
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(32, path);
    const String before = m->getWeightsInfo();
    try
    {
        m->setWeights("/nonexistent/model.safetensors");
        ADD_FAILURE();
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("/nonexistent/model.safetensors"), std::string::npos) << e.msg;
    }
    std::vector<uchar> corrupt = { 1, 2, 3 };
    EXPECT_THROW(m->setWeights(corrupt), cv::Exception);
    // a file whose own matcher parameters are impossible
    dttest::StMetadata md = dttest::edgeCnnMetadata();
    md["census_window"] = "4";
    std::vector<uchar> bad = dttest::safetensorsBytes(dttest::randomEdgeCnn({ 4 }, { 1 }, 5), md);
    EXPECT_THROW(m->setWeights(bad), cv::Exception);
    EXPECT_EQ(m->getWeightsInfo(), before);
    EXPECT_DOUBLE_EQ(m->getAlpha(), 0.3);
    EXPECT_EQ(m->getBlockSize(), 7);
}

TEST(EndToEndWeights, LearnedWeightsRunOnARealPairOnBothPaths)
{
    const std::string path = writeModel("matcher_weights3.safetensors", 6);
    std::ifstream f(path, std::ios::binary);
    std::vector<uchar> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    dttest::Scene s = dttest::loadScene("middlebury2001", "tsukuba");
    Ptr<StereoDTMatcher> ocl = StereoDTMatcher::create(s.ndisp),
                         ref = StereoDTMatcher::create(s.ndisp);
    ocl->setWeights(bytes);
    ref->setWeights(bytes);
    ocl->setExecutionMode(StereoDTMatcher::EXEC_OPENCL);
    ref->setExecutionMode(StereoDTMatcher::EXEC_REFERENCE);
    ocl->setProfiling(true);
    Mat dOcl, dRef, dClassical;
    ocl->compute(s.left, s.right, dOcl);
    ref->compute(s.left, s.right, dRef);
    EXPECT_GE(countNonZero(dOcl == dRef), int(0.99 * dOcl.total()));
    // the model is used: a random network gives other weights than the classical formula
    StereoDTMatcher::create(s.ndisp, String())->compute(s.left, s.right, dClassical);
    EXPECT_LT(countNonZero(dOcl == dClassical), int(dOcl.total()));
    // and the result is still a disparity map of the scene (random weights smooth less well)
    Mat_<float> d;
    dOcl.convertTo(d, CV_32F, 1.0 / 16);
    EXPECT_LT(dttest::badPercent(d, s.gt, 2.0f), 20.0);

    const auto times = ocl->getStageTimes();
    bool sawCnn = false;
    for (const auto& t : times)
    {
        EXPECT_GE(t.second, 0.0);
        sawCnn |= t.first == "edge weights (CNN, both views)";
    }
    EXPECT_TRUE(sawCnn);
    // census and fused cost + DT + WTA per view, both views' edge weights in one batch, then
    // check/fill, the fill's weighted median and the median
    EXPECT_EQ(times.size(), 8u);
    EXPECT_EQ(times[times.size() - 2].first, "weighted median of the fill");
}

TEST(ApiWeights, ImageTooSmallForTheNetwork)
{
    const std::string path = writeModel("matcher_weights4.safetensors", 7);  // 3 stages: >= 7 px
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create(2, path);
    Mat l(5, 40, CV_8UC3, Scalar::all(9)), d;
    try
    {
        m->compute(l, l, d);
        ADD_FAILURE();
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find("needs at least 7 pixels"), std::string::npos) << e.msg;
    }
}

// The built-in model (embedded at build time from models/) is one call away from the default
// classical weights, and save/load keeps the choice.
TEST(ApiWeights, BuiltinModelIsOneCallAway)
{
    const String builtin = StereoDTMatcher::builtinWeights();
    EXPECT_EQ(builtin.rfind("builtin:", 0), 0u) << builtin;
    Ptr<StereoDTMatcher> m = StereoDTMatcher::create();
    EXPECT_EQ(m->getWeightsInfo().rfind("classical", 0), 0u) << m->getWeightsInfo();
    m->setWeights(builtin);
    EXPECT_NE(m->getWeightsInfo().find(builtin), std::string::npos) << m->getWeightsInfo();
    EXPECT_NE(StereoDTMatcher::create(64, builtin)->getWeightsInfo().find(builtin),
              std::string::npos);

    const std::string yml = std::string(OPENCV_DT_BINARY_DIR) + "/matcher_builtin.yml";
    m->save(yml);
    EXPECT_NE(Algorithm::load<StereoDTMatcher>(yml)->getWeightsInfo().find(builtin),
              std::string::npos);
    m->setWeights(String());  // classical is recorded as such: a built-in matcher reads it back
    m->save(yml);
    Ptr<StereoDTMatcher> r = StereoDTMatcher::create(64, builtin);
    r->read(FileStorage(yml, FileStorage::READ).getFirstTopLevelNode());
    EXPECT_EQ(r->getWeightsInfo().rfind("classical", 0), 0u) << r->getWeightsInfo();
    std::remove(yml.c_str());

    // An unknown built-in name says which one exists and changes nothing.
    r->setWeights(builtin);
    try
    {
        r->setWeights("builtin:nonexistent.safetensors");
        ADD_FAILURE();
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.msg.find(builtin), std::string::npos) << e.msg;
    }
    EXPECT_NE(r->getWeightsInfo().find(builtin), std::string::npos);
}

TEST(ApiWeights, BuiltinModelFallsBackToClassicalOnTinyImages)
{
    // 5 rows are fewer than the built-in network needs; the matcher still works and gives
    // exactly the classical result (an explicitly loaded file throws instead, see above).
    Mat l, r, dBuiltin, dClassical;
    dttest::shiftedPair(Size(60, 5), CV_8UC3, 3, 11, l, r);
    StereoDTMatcher::create(8, StereoDTMatcher::builtinWeights())->compute(l, r, dBuiltin);
    StereoDTMatcher::create(8)->compute(l, r, dClassical);
    EXPECT_EQ(countNonZero(dBuiltin != dClassical), 0);
}
