// SPDX-License-Identifier: Apache-2.0
// Validation of edge-CNN weights files: every malformed case raises a cv::Exception naming the
// file (and the tensor) and saying what was expected; a failed load returns nothing.
#include "edge_cnn_cases.hpp"
#include "stages/edge_cnn.hpp"

#include <gtest/gtest.h>
#include <opencv2/core/utility.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

using namespace cv;
using namespace cv::dt;
using dttest::StParts;
using nlohmann::json;

namespace {

const char* kName = "bad_weights.safetensors";

dttest::StTensors validTensors()
{
    return dttest::randomEdgeCnn({ 3, 4 }, { 1, 2 }, 5);
}

// Loads `bytes`; expects a cv::Exception whose message holds the file name and every `parts`.
void expectError(const std::vector<uchar>& bytes, const std::vector<std::string>& parts)
{
    std::shared_ptr<const EdgeCnn> net;
    try
    {
        net = EdgeCnn::loadFromMemory(bytes, kName);
        ADD_FAILURE() << "no exception; expected one mentioning '" << parts.front() << "'";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find(kName), std::string::npos) << e.err;
        for (const std::string& p : parts)
            EXPECT_NE(e.err.find(p), std::string::npos) << "'" << p << "' not in: " << e.err;
    }
    EXPECT_FALSE(net);
}

// A valid file, edited by `edit` (header and data) before framing.
std::vector<uchar> edited(const std::function<void(StParts&)>& edit,
                          dttest::StTensors t = validTensors(),
                          dttest::StMetadata m = dttest::edgeCnnMetadata())
{
    StParts p = dttest::safetensorsParts(t, m);
    edit(p);
    return dttest::safetensorsFrame(p);
}

std::vector<uchar> withMetadata(const std::string& key, const char* value)
{
    dttest::StMetadata m = dttest::edgeCnnMetadata();
    if (value)
        m[key] = value;
    else
        m.erase(key);
    return dttest::safetensorsBytes(validTensors(), m);
}

}  // namespace

TEST(SafetensorsFile, ValidFileLoads)
{
    const std::vector<uchar> bytes =
        dttest::safetensorsBytes(validTensors(), dttest::edgeCnnMetadata());
    auto net = EdgeCnn::loadFromMemory(bytes, "ok");
    ASSERT_TRUE(net);
    EXPECT_EQ(net->numStages(), 2);
    EXPECT_EQ(net->metadata().size(), dttest::edgeCnnMetadata().size());
    // Without header padding too (padding is optional).
    StParts p = dttest::safetensorsParts(validTensors(), dttest::edgeCnnMetadata());
    EXPECT_TRUE(
        EdgeCnn::loadFromMemory(dttest::safetensorsFrame(p.header.dump(), p.data, false), "ok"));
}

TEST(SafetensorsFile, MissingFile)
{
    const std::string path = "/nonexistent/dir/edge.safetensors";
    std::shared_ptr<const EdgeCnn> net;
    try
    {
        net = EdgeCnn::load(path);
        ADD_FAILURE() << "no exception";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find(path), std::string::npos) << e.err;
        EXPECT_NE(e.err.find("cannot open"), std::string::npos) << e.err;
    }
    EXPECT_FALSE(net);
}

TEST(SafetensorsFile, ShortAndAbsurdFraming)
{
    expectError({}, { "too short" });
    expectError({ 1, 0, 0 }, { "too short" });
    // Header length beyond the file (a truncated file).
    std::vector<uchar> b = dttest::safetensorsBytes(validTensors(), dttest::edgeCnnMetadata());
    uint64_t n = 0;
    for (int i = 7; i >= 0; --i) n = (n << 8) | b[size_t(i)];
    b.resize(8 + n / 2);
    expectError(b, { "exceeds the file", "shorter than its header" });
    // Absurd header length (> 100 MB) in a small file.
    std::vector<uchar> big(64, ' ');
    big[0] = 0;
    big[1] = 0;
    big[2] = 0;
    big[3] = 0x10;
    big[4] = 0;
    big[5] = 0;
    big[6] = 0;
    big[7] = 0;  // 256 MB
    expectError(big, { "absurd header length", "100 MB" });
    // Truncated data area: the offsets then point outside it.
    std::vector<uchar> t = dttest::safetensorsBytes(validTensors(), dttest::edgeCnnMetadata());
    t.resize(t.size() - 3);
    expectError(t, { "outside the data area" });
}

TEST(SafetensorsFile, HeaderNotJsonObject)
{
    expectError(dttest::safetensorsFrame("{\"a\": [1, 2", {}), { "not valid JSON" });
    expectError(dttest::safetensorsFrame("[1, 2, 3]", {}), { "not a JSON object" });
    expectError(edited([](StParts& p) { p.header["__metadata__"] = json::array({ 1 }); }),
                { "__metadata__" });
    expectError(edited([](StParts& p) { p.header["__metadata__"]["sigma"] = 2.5; }),
                { "metadata 'sigma'", "not a string" });
}

TEST(SafetensorsFile, TensorEntries)
{
    expectError(edited([](StParts& p) { p.header["side1.bias"]["dtype"] = "F64"; }),
                { "tensor 'side1.bias'", "unknown or unsupported dtype 'F64'", "F32 or F16" });
    expectError(edited([](StParts& p) { p.header["side1.bias"]["dtype"] = "BF16"; }),
                { "tensor 'side1.bias'", "dtype 'BF16'" });
    expectError(edited([](StParts& p) { p.header["side1.bias"].erase("shape"); }),
                { "tensor 'side1.bias'", "'dtype', 'shape' and 'data_offsets'" });
    expectError(edited([](StParts& p) { p.header["side1.bias"]["shape"] = json::array({ -8 }); }),
                { "tensor 'side1.bias'", "non-negative integers" });
    expectError(
        edited([](StParts& p) { p.header["side1.bias"]["data_offsets"] = json::array({ 4 }); }),
        { "tensor 'side1.bias'", "[begin, end]" });
    // Offsets outside the data area.
    expectError(edited([](StParts& p) {
                    const uint64_t n = p.data.size();
                    p.header["fuse.bias"]["data_offsets"] = json::array({ n - 4, n + 4 });
                }),
                { "tensor 'fuse.bias'", "outside the data area" });
    // Not ordered (begin > end).
    expectError(edited([](StParts& p) {
                    auto o = p.header["fuse.bias"]["data_offsets"];
                    p.header["fuse.bias"]["data_offsets"] = json::array({ o[1], o[0] });
                }),
                { "tensor 'fuse.bias'", "not ordered" });
    // Overlapping: fuse.bias moved onto the first 8 bytes of fuse.weight.
    expectError(edited([](StParts& p) {
                    const uint64_t b = p.header["fuse.weight"]["data_offsets"][0].get<uint64_t>();
                    p.header["fuse.bias"]["data_offsets"] = json::array({ b, b + 8 });
                }),
                { "overlaps", "fuse." });
    // Data size not matching shape x dtype size.
    expectError(edited([](StParts& p) { p.header["side2.bias"]["shape"] = json::array({ 7 }); }),
                { "tensor 'side2.bias'", "does not match shape [7] x F32", "expected 28 bytes" });
    expectError(edited([](StParts& p) { p.header["side2.bias"]["dtype"] = "F16"; }),
                { "tensor 'side2.bias'", "does not match shape [8] x F16" });
}

TEST(SafetensorsFile, MissingOrUnexpectedTensors)
{
    expectError(edited([](StParts& p) { p.header.erase("side2.bias"); }),
                { "tensor 'side2.bias'", "missing" });
    expectError(edited([](StParts& p) { p.header.erase("stage2.conv2.bias"); }),
                { "tensor 'stage2.conv2.bias'", "missing" });
    expectError(edited([](StParts& p) { p.header.erase("fuse.weight"); }),
                { "tensor 'fuse.weight'", "missing" });
    dttest::StTensors t = validTensors();
    RNG rng(1);
    dttest::StTensors extra = t;
    extra["extra.weight"] = dttest::randomTensor(rng, { 2 }, 0.1);
    expectError(dttest::safetensorsBytes(extra, dttest::edgeCnnMetadata()),
                { "tensor 'extra.weight'", "unexpected tensor" });
}

// HED's learned side upsampling (a ConvTranspose2d per side) is not supported: the trainer does
// not produce it. A file holding one is refused, whichever side, saying what is supported.
TEST(SafetensorsFile, LearnedUpsamplingIsRefused)
{
    RNG rng(2);
    for (int s : { 1, 2, 5 })
    {
        dttest::StTensors t = validTensors();  // 2 stages
        const std::string name = cv::format("side%d.up.weight", s);
        t[name] = dttest::randomTensor(rng, { 8, 8, 2 << (s - 1), 2 << (s - 1) }, 0.1);
        expectError(dttest::safetensorsBytes(t, dttest::edgeCnnMetadata()),
                    { "tensor '" + name + "'",
                      "learned side upsampling (a ConvTranspose2d) is not supported",
                      "upsampled bilinearly", "side{s}.weight/bias and fuse.weight/bias only" });
    }
    auto plain = EdgeCnn::loadFromMemory(
        dttest::safetensorsBytes(validTensors(), dttest::edgeCnnMetadata()), kName);
    EXPECT_NE(plain->info().find("bilinear side upsampling"), std::string::npos) << plain->info();
}

TEST(SafetensorsFile, ShapesMustChain)
{
    auto withTensor = [](const std::string& name, std::vector<int64_t> shape) {
        dttest::StTensors t = validTensors();
        RNG rng(3);
        t[name] = dttest::randomTensor(rng, shape, 0.1);
        return dttest::safetensorsBytes(t, dttest::edgeCnnMetadata());
    };
    // stage1 has 3 outputs: stage2.conv1 must take 3 inputs.
    expectError(withTensor("stage2.conv1.weight", { 4, 5, 3, 3 }),
                { "tensor 'stage2.conv1.weight'", "does not chain", "[out, 3, 3, 3]" });
    expectError(withTensor("stage1.conv1.weight", { 3, 1, 3, 3 }),
                { "tensor 'stage1.conv1.weight'", "does not chain" });
    expectError(withTensor("stage1.conv1.weight", { 3, 3, 5, 5 }),
                { "tensor 'stage1.conv1.weight'", "[out, 3, 3, 3]" });
    expectError(withTensor("stage1.conv1.bias", { 4 }),
                { "tensor 'stage1.conv1.bias'", "expected [3]" });
    expectError(withTensor("side2.weight", { 8, 3, 1, 1 }),
                { "tensor 'side2.weight'", "[8, 4, 1, 1]" });
    expectError(withTensor("side1.weight", { 4, 3, 1, 1 }),
                { "tensor 'side1.weight'", "[8, 3, 1, 1]" });
    expectError(withTensor("fuse.weight", { 2, 24, 1, 1 }),
                { "tensor 'fuse.weight'", "[2, 16, 1, 1]", "8 x 2 stages" });
    expectError(withTensor("fuse.weight", { 3, 16, 1, 1 }),
                { "tensor 'fuse.weight'", "does not chain" });
}

TEST(SafetensorsFile, StageCount)
{
    StParts none;
    none.header = json::object();
    none.header["__metadata__"] = dttest::edgeCnnMetadata();
    expectError(dttest::safetensorsFrame(none), { "stage1.conv1.weight", "1 to 5 stages" });
    expectError(dttest::safetensorsBytes(
                    dttest::randomEdgeCnn({ 2, 2, 2, 2, 2, 2 }, { 1, 1, 1, 1, 1, 1 }, 6),
                    dttest::edgeCnnMetadata()),
                { "6 stages", "expected 1 to 5" });
    EXPECT_TRUE(EdgeCnn::loadFromMemory(
        dttest::safetensorsBytes(dttest::randomEdgeCnn({ 2, 2, 2, 2, 2 }, { 1, 1, 1, 1, 1 }, 6),
                                 dttest::edgeCnnMetadata()),
        "five"));
    EXPECT_TRUE(EdgeCnn::loadFromMemory(
        dttest::safetensorsBytes(dttest::randomEdgeCnn({ 2 }, { 1 }, 6), dttest::edgeCnnMetadata()),
        "one"));
}

TEST(SafetensorsFile, NonFiniteValues)
{
    for (float bad :
         { std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity() })
        for (const char* dtype : { "F32", "F16" })
        {
            dttest::StTensors t = validTensors();
            t["stage2.conv2.weight"].values[17] = bad;
            t["stage2.conv2.weight"].dtype = dtype;
            expectError(
                dttest::safetensorsBytes(t, dttest::edgeCnnMetadata()),
                { "tensor 'stage2.conv2.weight'", "element 17", std::isnan(bad) ? "NaN" : "Inf" });
        }
}

TEST(SafetensorsFile, Metadata)
{
    expectError(withMetadata("format", nullptr),
                { "metadata 'format' missing", "opencv_dt.edge_cnn" });
    expectError(withMetadata("format", "pytorch"),
                { "wrong format tag 'pytorch'", "opencv_dt.edge_cnn" });
    expectError(withMetadata("format_version", "2"), { "unsupported format_version '2'" });
    expectError(withMetadata("format_version", nullptr), { "metadata 'format_version' missing" });
    expectError(withMetadata("architecture", nullptr), { "metadata 'architecture' missing" });
    expectError(withMetadata("mean", nullptr),
                { "metadata 'mean' missing", "3 comma-separated numbers" });
    expectError(withMetadata("mean", "1,2"),
                { "metadata 'mean' = '1,2'", "3 comma-separated numbers" });
    expectError(withMetadata("mean", "1,2,3,4"), { "metadata 'mean'" });
    expectError(withMetadata("mean", "1,x,3"), { "metadata 'mean'" });
    expectError(withMetadata("mean", "1,2,"), { "metadata 'mean'" });
    expectError(withMetadata("sigma", nullptr), { "metadata 'sigma' missing" });
    expectError(withMetadata("sigma", "-1"), { "metadata 'sigma' = '-1'", "positive number" });
    expectError(withMetadata("sigma", "0"), { "metadata 'sigma'", "positive number" });
    expectError(withMetadata("sigma", "abc"), { "metadata 'sigma'", "positive number" });
    expectError(withMetadata("sigma", "nan"), { "metadata 'sigma'", "positive number" });
    expectError(withMetadata("input_scale", "1e999"),
                { "metadata 'input_scale'", "positive number" });
    expectError(withMetadata("input_scale", nullptr), { "metadata 'input_scale' missing" });
    expectError(withMetadata("channel_order", "RGBA"),
                { "metadata 'channel_order' = 'RGBA'", "\"RGB\" or \"BGR\"" });
    expectError(withMetadata("channel_order", nullptr), { "metadata 'channel_order' missing" });
    expectError(withMetadata("alpha", "high"), { "metadata 'alpha'", "not a number" });
    expectError(withMetadata("census_window", "4.5"), { "metadata 'census_window'", "integer" });
    // Optional keys are exposed as they are.
    auto net = EdgeCnn::loadFromMemory(withMetadata("temperature", "0.7"), "t");
    EXPECT_EQ(net->metadata().at("temperature"), "0.7");
    EXPECT_EQ(net->metadata().at("format"), "opencv_dt.edge_cnn");
}

TEST(SafetensorsFile, LoadFromFileNamesThePath)
{
    const std::string path = cv::tempfile("_bad.safetensors");
    dttest::writeBytes(path, withMetadata("sigma", "-3"));
    std::shared_ptr<const EdgeCnn> net;
    EXPECT_THROW(net = EdgeCnn::load(path), cv::Exception);
    EXPECT_FALSE(net);
    try
    {
        EdgeCnn::load(path);
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find(path), std::string::npos) << e.err;
    }
    std::remove(path.c_str());
}

// Issue 16: the header is strict JSON, and nothing nlohmann would skip or resolve silently passes.
TEST(SafetensorsFile, StrictHeader)
{
    const StParts valid = dttest::safetensorsParts(validTensors(), dttest::edgeCnnMetadata());
    const std::string text = valid.header.dump();
    // A duplicate key (last wins in nlohmann): at the top level, in the metadata, in an entry.
    const std::string sigma = "\"sigma\":\"2.5\"";
    ASSERT_NE(text.find(sigma), std::string::npos);
    std::string dup = text;
    dup.insert(dup.find(sigma), sigma + ",");
    expectError(dttest::safetensorsFrame(dup, valid.data), { "key 'sigma' appears twice" });
    const std::string entry = "\"fuse.bias\":{";
    std::string dupEntry = text;
    dupEntry.insert(dupEntry.find(entry) + entry.size(), "\"dtype\":\"F16\",");
    expectError(dttest::safetensorsFrame(dupEntry, valid.data), { "key 'dtype' appears twice" });
    std::string dupTensor = text;
    const size_t fuse = dupTensor.find(entry), end = dupTensor.find('}', fuse) + 1;
    dupTensor.insert(fuse, dupTensor.substr(fuse, end - fuse) + ",");
    expectError(dttest::safetensorsFrame(dupTensor, valid.data),
                { "key 'fuse.bias' appears twice" });
    // A UTF-8 byte-order mark, NUL padding.
    expectError(dttest::safetensorsFrame("\xEF\xBB\xBF" + text, valid.data), { "byte-order mark" });
    std::string nul = text;
    nul.append(8 - nul.size() % 8 + 8, '\0');
    expectError(dttest::safetensorsFrame(nul, valid.data, false),
                { "is NUL", "padded with spaces" });
    // An unknown field in a tensor entry.
    expectError(edited([](StParts& p) { p.header["side1.bias"]["strides"] = json::array({ 1 }); }),
                { "tensor 'side1.bias'", "unknown field 'strides'" });
    // Space padding, as the format allows, still loads.
    std::string spaced = text;
    spaced.append(13, ' ');
    EXPECT_NO_THROW(
        EdgeCnn::loadFromMemory(dttest::safetensorsFrame(spaced, valid.data, false), kName));
}

// Shapes and numbers whose arithmetic would overflow are refused before it happens (UBSan: a
// signed overflow and a double-to-int conversion, rejected by luck before).
TEST(SafetensorsFile, OverflowingShapesAndNumbers)
{
    const int64_t big = int64_t(1) << 31;
    expectError(edited([&](StParts& p) {
                    p.header["side1.bias"]["shape"] = json::array({ big, 512, big });
                }),
                { "tensor 'side1.bias'", "absurdly large" });
    expectError(withMetadata("census_window", "1e300"), { "census_window" });
    expectError(withMetadata("census_window", "1e30"),
                { "census_window", "not a positive integer" });
    expectError(withMetadata("census_window", "3000000000"), { "census_window" });
    expectError(withMetadata("input_scale", "1e300"), { "input_scale", "not a positive number" });
    expectError(withMetadata("mean", "1e300,0,0"), { "mean" });
}

// Finite numbers whose results cannot be finite: the loader foresees them (activation bounds,
// the prior's sigmas), instead of NaN edge weights at compute().
TEST(SafetensorsFile, ValuesWhoseResultsCannotBeFinite)
{
    const float huge = 3.4e38f;
    dttest::StTensors t = validTensors();
    t["fuse.weight"].values[0] = huge;
    expectError(dttest::safetensorsBytes(t, dttest::edgeCnnMetadata()),
                { "outputs of fuse", "beyond" });
    t = validTensors();
    for (size_t i = 0; i < t["stage1.conv1.weight"].values.size(); ++i)
        t["stage1.conv1.weight"].values[i] = i % 2 ? huge : -huge;
    expectError(dttest::safetensorsBytes(t, dttest::edgeCnnMetadata()),
                { "outputs of stage1.conv1" });
    expectError(withMetadata("input_scale", "1e38"), { "the input layer", "input_scale" });
    dttest::StMetadata prior = dttest::edgeCnnMetadata();
    prior["prior"] = "classical";
    prior["prior_sigma_spatial"] = "45";
    prior["prior_sigma_color"] = "1e-45";
    expectError(dttest::safetensorsBytes(validTensors(), prior),
                { "prior_sigma_color", "outside [1e-06, 1e+06]" });
    // The range's own ends are in it, as for setSigmaColor (compared as doubles: float(1e-6) < 1e-6).
    for (const char* edge : { "1e-6", "1e6" })
    {
        prior["prior_sigma_color"] = edge;
        try
        {
            EdgeCnn::loadFromMemory(dttest::safetensorsBytes(validTensors(), prior), "prior");
        }
        catch (const cv::Exception& e)
        {
            EXPECT_EQ(e.msg.find("prior_sigma_color"), std::string::npos) << edge << ": " << e.msg;
        }
    }
    // The bound is not so tight that it refuses the shipped models.
    for (const char* f :
         { "/../models/edge_cnn_small.safetensors", "/data/golden/golden_model.safetensors",
           "/data/golden/golden_prior_model.safetensors" })
        EXPECT_NO_THROW(EdgeCnn::load(std::string(OPENCV_DT_TESTS_DIR) + f)) << f;
}

TEST(SafetensorsFile, DirectoryIsRefusedWithACvException)
{
    try
    {
        EdgeCnn::load(OPENCV_DT_TESTS_DIR);
        ADD_FAILURE() << "no exception for a directory";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(e.err.find("is a directory"), std::string::npos) << e.err;
    }
}
