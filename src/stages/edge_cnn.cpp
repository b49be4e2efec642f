// SPDX-License-Identifier: Apache-2.0
// The edge CNN: loading and validating the safetensors weights file (docs/weights-format.md)
// and the forward pass on Mats (C++ reference) and UMats (OpenCL).
#include "stages/edge_cnn.hpp"
#include "stages/stages.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/core/ocl.hpp>

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

namespace cv { namespace dt {

namespace {

constexpr uint64_t kMaxHeader = 100u * 1024u * 1024u;
constexpr int64_t kMaxNumel = int64_t(1) << 40;
// The largest activation the network may reach (checkActivationBound): far enough below FLT_MAX
// that float sums of such terms, with their rounding, stay finite.
constexpr double kMaxActivation = 1e37;
constexpr int kSideMaps = 8;
constexpr int kMaxStages = 5;

[[noreturn]] void fail(const std::string& source, const std::string& msg)
{
    CV_Error(Error::StsParseError, "opencv_dt: edge CNN weights '" + source + "': " + msg);
}

[[noreturn]] void failTensor(const std::string& source, const std::string& tensor,
                             const std::string& msg)
{
    fail(source, "tensor '" + tensor + "': " + msg);
}

std::string shapeStr(const std::vector<int64_t>& s)
{
    std::string r = "[";
    for (size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
    return r + "]";
}

std::string trim(const std::string& s)
{
    size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

bool parseNumber(const std::string& text, double& v)
{
    const std::string t = trim(text);
    if (t.empty()) return false;
    char* end = nullptr;
    errno = 0;
    v = std::strtod(t.c_str(), &end);
    return errno == 0 && end == t.c_str() + t.size() && std::isfinite(v) &&
           std::fabs(v) <= double(FLT_MAX);  // every number becomes a float
}

/** The header as JSON, strictly: no byte-order mark, no NUL byte, no key twice in an object
(nlohmann would skip the first two and keep the last value of a duplicate). */
nlohmann::json parseHeader(const uchar* begin, uint64_t n, const std::string& src)
{
    using nlohmann::json;
    if (n >= 3 && begin[0] == 0xEF && begin[1] == 0xBB && begin[2] == 0xBF)
        fail(src, "the header starts with a UTF-8 byte-order mark: expected plain JSON (pad "
                  "with spaces at the end only)");
    if (const void* nul = std::memchr(begin, 0, size_t(n)))
        fail(src,
             cv::format("byte %lld of the header is NUL: expected JSON padded with spaces only",
                        (long long)(static_cast<const uchar*>(nul) - begin)));
    std::vector<std::set<std::string>> keys;  // per open object, its keys so far
    std::string duplicate;
    json::parser_callback_t noDuplicates = [&](int, json::parse_event_t event, json& parsed) {
        if (event == json::parse_event_t::object_start)
            keys.emplace_back();
        else if (event == json::parse_event_t::object_end)
            keys.pop_back();
        else if (event == json::parse_event_t::key &&
                 !keys.back().insert(parsed.get<std::string>()).second && duplicate.empty())
            duplicate = parsed.get<std::string>();
        return true;
    };
    json header = json::parse(begin, begin + n, noDuplicates, false);
    if (header.is_discarded()) fail(src, "the header is not valid JSON");
    if (!duplicate.empty())
        fail(src, "key '" + duplicate +
                      "' appears twice in one JSON object of the header: "
                      "expected each key once");
    return header;
}

/** Whether `text` is an integer in [lo, hi] (a finite number, no fraction). */
bool integerIn(const std::string& text, double lo, double hi, double& v)
{
    return parseNumber(text, v) && v == std::floor(v) && v >= lo && v <= hi;
}

struct TensorEntry
{
    std::string name, dtype;
    std::vector<int64_t> shape;
    uint64_t begin = 0, end = 0;
    int64_t numel = 1;
};

using TensorTable = std::map<std::string, TensorEntry>;

/** The layers' weights as one kind of matrix (Mat on the host, UMat on a device), with the fuse
layer folded into the side outputs. The fuse is a 1x1 convolution of the S sides' 8 maps and
every step between a side's 1x1 convolution and the fuse is linear, so fuse(up(side(x))) =
up(F_s side(x)) summed over s, F_s being the fuse's 8 columns of side s: each side computes the
fuse's 2 maps of its own share first and only those 2 are upsampled, instead of 8 (bilinear
resampling also keeps constants, so the side's bias folds in too). The result is the same up to
float rounding (the trainer computes it unfolded; the golden tests bound the difference).
- `sides`: (F_s W_s, F_s b_s), 2 maps, at the side's resolution;
- `fuse`: the sum of the sides' 2-map shares ([I I ... I], 2 x 2S) plus the fuse's bias. */
template <class M> struct NetWeights
{
    std::vector<std::vector<std::pair<M, M>>> convs;  //!< per stage, per layer: weight, bias
    std::vector<std::pair<M, M>> sides;
    std::pair<M, M> fuse;
};

inline void assignWeight(const Mat& src, Mat& dst)
{
    dst = src;
}  // a header, no copy
inline void assignWeight(const Mat& src, UMat& dst)
{
    src.copyTo(dst);
}  // the one upload

/** a * b in double precision, rounded once to float. */
Mat productF32(const Mat& a, const Mat& b)
{
    Mat a64, b64, r;
    a.convertTo(a64, CV_64F);
    b.convertTo(b64, CV_64F);
    Mat(a64 * b64).convertTo(r, CV_32F);
    return r;
}

template <class M>
void collectWeights(const std::vector<EdgeCnn::Stage>& stages, const EdgeCnn::Layer& fuse,
                    NetWeights<M>& nw)
{
    auto take = [](const Mat& weight, const Mat& bias) {
        std::pair<M, M> p;
        assignWeight(weight, p.first);
        assignWeight(bias, p.second);
        return p;
    };
    const int S = int(stages.size());
    for (int s = 0; s < S; ++s)
    {
        const EdgeCnn::Stage& st = stages[size_t(s)];
        nw.convs.emplace_back();
        for (const EdgeCnn::Layer& l : st.convs) nw.convs.back().push_back(take(l.weight, l.bias));
        const Mat Fs = fuse.weight.colRange(s * kSideMaps, (s + 1) * kSideMaps);  // 2 x 8
        nw.sides.push_back(
            take(productF32(Fs, st.side.weight), productF32(Fs, st.side.bias.t()).t()));
    }
    Mat sum(2, 2 * S, CV_32F, Scalar(0));
    for (int s = 0; s < S; ++s)
    {
        sum.at<float>(0, 2 * s) = 1.0f;
        sum.at<float>(1, 2 * s + 1) = 1.0f;
    }
    nw.fuse = take(sum, fuse.bias);
}

}  // namespace

struct EdgeCnn::HostWeights : NetWeights<Mat>
{};

struct EdgeCnn::DeviceWeights : NetWeights<UMat>
{
    cv::ocl::Context context;  // keeps the context (and so the cache key) alive
};

struct EdgeCnnLoader
{
    static std::shared_ptr<const EdgeCnn> parse(const uchar* data, size_t size,
                                                const std::string& src);
    static void checkActivationBound(const EdgeCnn& net);

private:
    static void readMetadata(const std::map<std::string, std::string>& meta, EdgeCnn& net);
    static void readStructure(const TensorTable& tensors, const uchar* area, EdgeCnn& net);
};

namespace {

/** The largest |output| of a linear layer (rows of `weight`: the outputs; `bias` 1 x rows or
empty) for inputs of magnitude at most `in`: max_i sum_j |w_ij| in + |b_i|. */
double linearBound(const Mat& weight, const Mat& bias, double in)
{
    double worst = 0;
    for (int i = 0; i < weight.rows; ++i)
    {
        double sum = bias.empty() ? 0.0 : std::fabs(double(bias.at<float>(i)));
        for (int j = 0; j < weight.cols; ++j) sum += std::fabs(double(weight.at<float>(i, j))) * in;
        worst = std::max(worst, sum);
    }
    return worst;
}

}  // namespace

/** Every value the network computes before the fuse's sigmoid is finite when each layer's bound
(linearBound, from the input's range on) stays below kMaxActivation: a file whose numbers are
each finite but would overflow float (e.g. input_scale 1e38, weights near FLT_MAX) is refused
here instead of giving NaN weights. Pooling and bilinear resampling keep bounds. */
void EdgeCnnLoader::checkActivationBound(const EdgeCnn& net)
{
    auto check = [&](double bound, const std::string& layer) {
        if (!(bound <= kMaxActivation))
            fail(net.source_,
                 cv::format("the weights can drive the outputs of %s to %g, beyond the "
                            "%g that float arithmetic carries: input_scale, mean or "
                            "the tensors' magnitudes are too large",
                            layer.c_str(), bound, kMaxActivation));
        return bound;
    };
    double x = 0;
    for (int c = 0; c < 3; ++c)
        x = std::max(x, std::max(std::fabs(double(net.mean_[c])), std::fabs(255.0 - net.mean_[c])));
    x = check(x * net.inputScale_, "the input layer (input_scale x (pixel - mean))");
    std::vector<double> sides;
    for (size_t s = 0; s < net.stages_.size(); ++s)
    {
        const EdgeCnn::Stage& st = net.stages_[s];
        for (size_t l = 0; l < st.convs.size(); ++l)
            x = check(linearBound(st.convs[l].weight, st.convs[l].bias, x),
                      cv::format("stage%d.conv%d", int(s) + 1, int(l) + 1));
        sides.push_back(
            check(linearBound(st.side.weight, st.side.bias, x), cv::format("side%d", int(s) + 1)));
    }
    // The fuse: each column block s of its weight reads side s.
    const Mat& F = net.fuse_.weight;
    for (int i = 0; i < F.rows; ++i)
    {
        double sum = std::fabs(double(net.fuse_.bias.at<float>(i)));
        for (int j = 0; j < F.cols; ++j)
            sum += std::fabs(double(F.at<float>(i, j))) * sides[size_t(j / kSideMaps)];
        check(sum, "fuse");
    }
}

namespace {

/** The safetensors framing (docs/weights-format.md): an 8-byte little-endian header length, the
JSON header, the data area after it. */
struct Framing
{
    nlohmann::json header;
    const uchar* area = nullptr;
    uint64_t areaSize = 0;
};

Framing readFraming(const uchar* data, size_t size, const std::string& src)
{
    if (size < 8)
        fail(src, cv::format("file too short (%zu bytes): expected an 8-byte little-endian header "
                             "length, a JSON header and the tensor data",
                             size));
    uint64_t n = 0;
    for (int i = 7; i >= 0; --i) n = (n << 8) | data[i];
    if (n > kMaxHeader)
        fail(src, cv::format("absurd header length %llu (more than the 100 MB allowed)",
                             (unsigned long long)n));
    if (n > size - 8)
        fail(src, cv::format("header length %llu exceeds the file (%zu bytes): the file is shorter "
                             "than its header (truncated?)",
                             (unsigned long long)n, size));
    Framing f;
    f.header = parseHeader(data + 8, n, src);
    if (!f.header.is_object())
        fail(src, "the header is not a JSON object (expected {tensor name: {...}})");
    f.area = data + 8 + n;
    f.areaSize = size - 8 - n;
    return f;
}

/** __metadata__ as strings (empty when the header has none). */
std::map<std::string, std::string> metadataStrings(const nlohmann::json& header,
                                                   const std::string& src)
{
    std::map<std::string, std::string> meta;
    if (!header.contains("__metadata__")) return meta;
    const nlohmann::json& m = header["__metadata__"];
    if (!m.is_object()) fail(src, "__metadata__ is not a JSON object of strings");
    for (auto it = m.begin(); it != m.end(); ++it)
    {
        if (!it.value().is_string())
            fail(src, "metadata '" + it.key() +
                          "' is not a string (safetensors metadata maps "
                          "strings to strings)");
        meta[it.key()] = it.value().get<std::string>();
    }
    return meta;
}

/** The metadata's values, each read and checked, failing with the key and what was expected. */
class MetadataReader
{
public:
    MetadataReader(const std::map<std::string, std::string>& meta, const std::string& src)
        : meta_(meta), src_(src)
    {}

    const std::string& required(const char* key, const char* expected) const
    {
        auto it = meta_.find(key);
        if (it == meta_.end())
            fail(src_, std::string("metadata '") + key + "' missing: expected " + expected);
        return it->second;
    }

    double positiveDouble(const char* key) const
    {
        const std::string& t = required(key, "a positive number");
        double v;
        if (!parseNumber(t, v) || !(v > 0))
            fail(src_,
                 std::string("metadata '") + key + "' = '" + t + "' is not a positive number");
        return v;
    }

    float positiveNumber(const char* key) const { return float(positiveDouble(key)); }

    /** The classical weights' sigmas, in the range the matcher's setters accept (compared as
    doubles, as the setters do: float(1e-6) is below 1e-6). */
    float priorSigma(const char* key) const
    {
        const double v = positiveDouble(key);
        if (!(v >= stages::kMinSigma && v <= stages::kMaxSigma))
            fail(src_,
                 cv::format("metadata '%s' = '%s' is outside [%g, %g] (the classical weights' "
                            "sigmas)",
                            key, meta_.at(key).c_str(), stages::kMinSigma, stages::kMaxSigma));
        return float(v);
    }

    void mean(float out[3]) const
    {
        const std::string& t =
            required("mean", "3 comma-separated numbers, e.g. \"123.68,116.78,103.94\"");
        std::vector<std::string> parts;
        std::stringstream ss(t);
        std::string p;
        while (std::getline(ss, p, ',')) parts.push_back(p);
        if (!t.empty() && t.back() == ',') parts.push_back("");
        double v[3];
        if (parts.size() != 3 || !parseNumber(parts[0], v[0]) || !parseNumber(parts[1], v[1]) ||
            !parseNumber(parts[2], v[2]))
            fail(src_, "metadata 'mean' = '" + t + "' is not 3 comma-separated numbers");
        for (int c = 0; c < 3; ++c) out[c] = float(v[c]);
    }

    bool rgb() const
    {
        const std::string& t = required("channel_order", "\"RGB\" or \"BGR\"");
        if (t != "RGB" && t != "BGR")
            fail(src_, "metadata 'channel_order' = '" + t + "': expected \"RGB\" or \"BGR\"");
        return t == "RGB";
    }

    /** The matcher parameters the model was trained with, where the file gives them (the
    matcher adopts them: StereoDTMatcherImpl::adopt). Other keys, such as the trainer's
    `temperature`, are kept in metadata() unread. */
    void matcherParameters(std::optional<double>& alpha, std::optional<int>& censusWindow) const
    {
        double v;
        if (optionalNumber("alpha", v)) alpha = v;
        if (const std::string* t = optionalNumber("census_window", v))
        {
            if (!integerIn(*t, 1, INT_MAX, v))
                fail(src_,
                     "optional metadata 'census_window' = '" + *t + "' is not a positive integer");
            censusWindow = int(v);
        }
    }

private:
    /** The value of `key` (nullptr when absent) and the number it holds, in `v`. */
    const std::string* optionalNumber(const char* key, double& v) const
    {
        auto it = meta_.find(key);
        if (it == meta_.end()) return nullptr;
        if (!parseNumber(it->second, v))
            fail(src_, std::string("optional metadata '") + key + "' = '" + it->second +
                           "' is not a number");
        return &it->second;
    }

    const std::map<std::string, std::string>& meta_;
    const std::string& src_;
};

TensorEntry readTensorEntry(const std::string& name, const nlohmann::json& t, uint64_t areaSize,
                            const std::string& src)
{
    using nlohmann::json;
    TensorEntry e;
    e.name = name;
    if (!t.is_object() || !t.contains("dtype") || !t.contains("shape") ||
        !t.contains("data_offsets"))
        failTensor(src, name, "expected an object with 'dtype', 'shape' and 'data_offsets'");
    for (auto field = t.begin(); field != t.end(); ++field)
        if (field.key() != "dtype" && field.key() != "shape" && field.key() != "data_offsets")
            failTensor(src, name,
                       "unknown field '" + field.key() +
                           "': expected only 'dtype', "
                           "'shape' and 'data_offsets'");
    if (!t["dtype"].is_string())
        failTensor(src, name, "'dtype' is not a string (expected F32 or F16)");
    e.dtype = t["dtype"].get<std::string>();
    if (e.dtype != "F32" && e.dtype != "F16")
        failTensor(src, name,
                   "unknown or unsupported dtype '" + e.dtype + "' (expected F32 or F16)");
    const json& shape = t["shape"];
    if (!shape.is_array())
        failTensor(src, name, "'shape' is not an array of non-negative integers");
    for (const json& d : shape)
    {
        if (!d.is_number_integer() || d.get<int64_t>() < 0 || d.get<int64_t>() > (int64_t(1) << 31))
            failTensor(src, name, "'shape' is not an array of non-negative integers");
        e.shape.push_back(d.get<int64_t>());
        // Checked before the product, which must not overflow.
        if (e.shape.back() != 0 && e.numel > kMaxNumel / e.shape.back())
            failTensor(src, name, "'shape' is absurdly large");
        e.numel *= e.shape.back();
    }
    const json& off = t["data_offsets"];
    if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() ||
        !off[1].is_number_unsigned())
        failTensor(src, name, "'data_offsets' is not [begin, end] (two non-negative integers)");
    e.begin = off[0].get<uint64_t>();
    e.end = off[1].get<uint64_t>();
    const std::string offs = cv::format("data_offsets [%llu, %llu]", (unsigned long long)e.begin,
                                        (unsigned long long)e.end);
    if (e.begin > e.end) failTensor(src, name, offs + " not ordered: expected begin <= end");
    if (e.end > areaSize)
        failTensor(src, name,
                   offs + cv::format(" outside the data area of %llu bytes",
                                     (unsigned long long)areaSize));
    const uint64_t expected = uint64_t(e.numel) * (e.dtype == "F32" ? 4u : 2u);
    if (e.end - e.begin != expected)
        failTensor(src, name,
                   cv::format("data size %llu bytes does not match shape ",
                              (unsigned long long)(e.end - e.begin)) +
                       shapeStr(e.shape) + " x " + e.dtype +
                       cv::format(" (expected %llu bytes)", (unsigned long long)expected));
    return e;
}

void checkNoOverlap(const TensorTable& tensors, const std::string& src)
{
    std::vector<const TensorEntry*> byOffset;
    for (const auto& kv : tensors) byOffset.push_back(&kv.second);
    std::sort(byOffset.begin(), byOffset.end(), [](const TensorEntry* a, const TensorEntry* b) {
        return a->begin != b->begin ? a->begin < b->begin : a->end < b->end;
    });
    for (size_t i = 1; i < byOffset.size(); ++i)
        if (byOffset[i]->begin < byOffset[i - 1]->end)
            failTensor(src, byOffset[i]->name,
                       "data overlaps the data of tensor '" + byOffset[i - 1]->name +
                           "' (data_offsets must not overlap)");
}

/** Every entry of the header but __metadata__, each checked against the data area. */
TensorTable readTensorTable(const Framing& f, const std::string& src)
{
    TensorTable tensors;
    for (auto it = f.header.begin(); it != f.header.end(); ++it)
        if (it.key() != "__metadata__")
            tensors[it.key()] = readTensorEntry(it.key(), it.value(), f.areaSize, src);
    checkNoOverlap(tensors, src);
    return tensors;
}

/** The network's structure from the tensor table: stages, their layers and side outputs, the
fuse; each tensor's shape chained to the previous layer's, its values loaded as float. */
class StructureReader
{
public:
    StructureReader(const TensorTable& tensors, const uchar* area, const std::string& src)
        : tensors_(tensors), area_(area), src_(src)
    {}

    bool has(const std::string& k) const { return tensors_.count(k) != 0; }

    int countStages() const
    {
        int S = 0;
        while (has(cv::format("stage%d.conv1.weight", S + 1))) ++S;
        if (S == 0)
            fail(src_, "tensor 'stage1.conv1.weight' missing: expected 1 to 5 stages "
                       "stage{s}.conv{l}.weight");
        if (S > kMaxStages)
            failTensor(src_, cv::format("stage%d.conv1.weight", S),
                       cv::format("%d stages: expected 1 to 5", S));
        for (int s = 1; s <= kMaxStages; ++s)
        {
            const std::string un = cv::format("side%d.up.weight", s);
            if (has(un))
                failTensor(src_, un,
                           "learned side upsampling (a ConvTranspose2d) is not supported: the side "
                           "outputs are upsampled bilinearly, and a file holds "
                           "stage{s}.conv{l}.weight/bias, side{s}.weight/bias and "
                           "fuse.weight/bias only");
        }
        return S;
    }

    /** Stage s (from 1) reading `channels` channels, the outputs of `prevName`; both become the
    stage's last layer's. */
    EdgeCnn::Stage stage(int s, int& channels, std::string& prevName)
    {
        EdgeCnn::Stage stage;
        int L = 0;
        while (has(cv::format("stage%d.conv%d.weight", s, L + 1))) ++L;
        for (int l = 1; l <= L; ++l)
        {
            const std::string wn = cv::format("stage%d.conv%d.weight", s, l);
            stage.convs.push_back(conv3x3(s, l, channels, prevName));
            channels = stage.convs.back().cout;
            prevName = "'" + wn + "'";
        }
        const std::string sn = cv::format("side%d.weight", s);
        const TensorEntry& w =
            take(sn, { kSideMaps, channels, 1, 1 }, -1,
                 cv::format(" (8 maps from the %d channels of stage %d)", channels, s));
        const TensorEntry& b = take(cv::format("side%d.bias", s), { kSideMaps }, -1, "");
        stage.side.cin = channels;
        stage.side.cout = kSideMaps;
        stage.side.weight = load(w, kSideMaps, channels);
        stage.side.bias = load(b, 1, kSideMaps);
        return stage;
    }

    EdgeCnn::Layer fuse(int S)
    {
        const TensorEntry& w = take("fuse.weight", { 2, kSideMaps * S, 1, 1 }, -1,
                                    cv::format(" (fuse input = 8 x %d stages)", S));
        const TensorEntry& b = take("fuse.bias", { 2 }, -1, "");
        EdgeCnn::Layer fuse;
        fuse.cin = kSideMaps * S;
        fuse.cout = 2;
        fuse.weight = load(w, 2, kSideMaps * S);
        fuse.bias = load(b, 1, 2);
        return fuse;
    }

    /** Fails on a tensor that none of stage(), fuse() took. */
    void checkNoneLeft(int S) const
    {
        for (const auto& kv : tensors_)
            if (!taken_.count(kv.first))
                failTensor(
                    src_, kv.first,
                    cv::format("unexpected tensor (a network of %d stages has stage{s}.conv{l}"
                               ".weight/bias, side{s}.weight/bias, fuse.weight/bias only)",
                               S));
    }

private:
    EdgeCnn::Layer conv3x3(int s, int l, int channels, const std::string& prevName)
    {
        const std::string wn = cv::format("stage%d.conv%d.weight", s, l);
        const TensorEntry& w =
            take(wn, { 0, channels, 3, 3 }, 0,
                 cv::format(" (input channels %d = outputs of %s)", channels, prevName.c_str()));
        const int cout = int(w.shape[0]);
        const TensorEntry& b = take(cv::format("stage%d.conv%d.bias", s, l), { cout }, -1,
                                    " (one per output channel of '" + wn + "')");
        EdgeCnn::Layer layer;
        layer.cin = channels;
        layer.cout = cout;
        layer.weight = load(w, cout, channels * 9);
        layer.bias = load(b, 1, cout);
        return layer;
    }

    /** The tensor `name`, of `shape` (dimension `wildcardDim`, if any, any positive size). */
    const TensorEntry& take(const std::string& name, const std::vector<int64_t>& shape,
                            int wildcardDim, const std::string& why)
    {
        taken_.insert(name);
        std::string expectedStr = "[";
        for (size_t i = 0; i < shape.size(); ++i)
            expectedStr += (i ? ", " : "") +
                           (int(i) == wildcardDim ? std::string("out") : std::to_string(shape[i]));
        expectedStr += "]";
        auto it = tensors_.find(name);
        if (it == tensors_.end())
            failTensor(src_, name, "missing: expected shape " + expectedStr + why);
        const TensorEntry& e = it->second;
        bool ok = e.shape.size() == shape.size();
        for (size_t i = 0; ok && i < shape.size(); ++i)
            ok = int(i) == wildcardDim ? e.shape[i] > 0 : e.shape[i] == shape[i];
        if (!ok)
            failTensor(src_, name,
                       "shape " + shapeStr(e.shape) + " does not chain: expected " + expectedStr +
                           why);
        return e;
    }

    /** The tensor's values as a rows x cols float Mat; every value must be finite (the one
    place that keeps NaN and Inf out of the network). */
    Mat load(const TensorEntry& e, int rows, int cols) const
    {
        Mat m(rows, cols, CV_32F);
        const uchar* p = area_ + e.begin;
        if (e.dtype == "F32")
            std::memcpy(m.data, p, size_t(e.numel) * 4);
        else
        {
            Mat h(rows, cols, CV_16F);
            std::memcpy(h.data, p, size_t(e.numel) * 2);
            h.convertTo(m, CV_32F);
        }
        const float* v = m.ptr<float>();
        for (int64_t i = 0; i < e.numel; ++i)
            if (!std::isfinite(v[i]))
                failTensor(src_, e.name,
                           cv::format("element %lld is %s: expected finite values", (long long)i,
                                      std::isnan(v[i]) ? "NaN" : "Inf"));
        return m;
    }

    const TensorTable& tensors_;
    const uchar* area_;
    const std::string& src_;
    std::set<std::string> taken_;
};

}  // namespace

void EdgeCnnLoader::readMetadata(const std::map<std::string, std::string>& meta, EdgeCnn& net)
{
    const MetadataReader r(meta, net.source_);
    const std::string& format = r.required("format", "\"opencv_dt.edge_cnn\"");
    if (format != "opencv_dt.edge_cnn")
        fail(net.source_, "wrong format tag '" + format +
                              "': expected metadata format = \"opencv_dt.edge_cnn\"");
    const std::string& version = r.required("format_version", "\"1\"");
    if (version != "1")
        fail(net.source_,
             "unsupported format_version '" + version + "': this library reads version \"1\"");
    r.required("architecture", "a string naming the architecture");
    r.mean(net.mean_);
    net.rgb_ = r.rgb();
    net.inputScale_ = r.positiveNumber("input_scale");
    net.sigma_ = r.positiveNumber("sigma");
    if (meta.count("prior"))
    {
        const std::string& t = meta.at("prior");
        if (t != "classical")
            fail(net.source_,
                 "metadata 'prior' = '" + t + "': expected \"classical\" (or no 'prior' key)");
        net.prior_ = true;
        const float sigmaSpatial = r.priorSigma("prior_sigma_spatial");
        stages::edgeWeightCoefficients(sigmaSpatial, r.priorSigma("prior_sigma_color"), net.priorA_,
                                       net.priorB_);
    }
    r.matcherParameters(net.trainedAlpha_, net.trainedCensusWindow_);
    net.metadata_ = meta;
}

void EdgeCnnLoader::readStructure(const TensorTable& tensors, const uchar* area, EdgeCnn& net)
{
    StructureReader r(tensors, area, net.source_);
    const int S = r.countStages();
    int channels = 3;
    std::string prevName = "the 3 input channels";
    for (int s = 1; s <= S; ++s) net.stages_.push_back(r.stage(s, channels, prevName));
    net.fuse_ = r.fuse(S);
    r.checkNoneLeft(S);
    for (const auto& kv : tensors) net.parameterCount_ += kv.second.numel;
}

std::shared_ptr<const EdgeCnn> EdgeCnnLoader::parse(const uchar* data, size_t size,
                                                    const std::string& src)
{
    const Framing f = readFraming(data, size, src);
    const std::map<std::string, std::string> meta = metadataStrings(f.header, src);
    std::shared_ptr<EdgeCnn> net = std::make_shared<EdgeCnn>();
    net->source_ = src;
    readMetadata(meta, *net);
    readStructure(readTensorTable(f, src), f.area, *net);
    checkActivationBound(*net);
    auto host = std::make_shared<EdgeCnn::HostWeights>();
    collectWeights(net->stages_, net->fuse_, *host);
    for (size_t s = 0; s < host->sides.size(); ++s)
        if (!cv::checkRange(host->sides[s].first) || !cv::checkRange(host->sides[s].second))
            fail(src, cv::format("side%d folded with its share of the fuse (fuse.weight x side%d) "
                                 "overflows float: the weights are too large",
                                 int(s) + 1, int(s) + 1));
    net->hostWeights_ = host;
    return net;
}

// ---- EdgeCnn -----------------------------------------------------------------------------------
std::shared_ptr<const EdgeCnn> EdgeCnn::load(const std::string& path)
{
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        fail(path, "is a directory: expected a weights file (.safetensors)");
    std::ifstream f(path, std::ios::binary);
    if (!f) fail(path, "cannot open the file (missing or unreadable)");
    std::vector<uchar> bytes;
    try
    {
        bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    }
    catch (const std::exception& e)  // libstdc++ throws from the read of, e.g., a directory
    {
        fail(path, std::string("cannot read the file: ") + e.what());
    }
    if (f.bad()) fail(path, "cannot read the file");
    return EdgeCnnLoader::parse(bytes.data(), bytes.size(), path);
}

std::shared_ptr<const EdgeCnn> EdgeCnn::loadFromMemory(const std::vector<uchar>& bytes,
                                                       const std::string& sourceName)
{
    return EdgeCnnLoader::parse(bytes.data(), bytes.size(), sourceName);
}

std::string EdgeCnn::architecture() const
{
    return metadata_.at("architecture");
}
std::string EdgeCnn::source() const
{
    return source_;
}
const std::map<std::string, std::string>& EdgeCnn::metadata() const
{
    return metadata_;
}
int EdgeCnn::minImageSize() const
{
    return (1 << numStages()) - 1;
}

std::string EdgeCnn::info() const
{
    std::string widths, layers;
    for (size_t s = 0; s < stages_.size(); ++s)
    {
        widths += (s ? "/" : "") + std::to_string(stages_[s].convs.back().cout);
        layers += (s ? "/" : "") + std::to_string(stages_[s].convs.size());
    }
    std::string up = "bilinear side upsampling";
    if (prior_) up += ", refining the classical weights";
    return cv::format("edge CNN '%s': %d stages, widths %s, layers %s, %lld parameters, %s, %s, "
                      "sigma %g, from '%s'",
                      architecture().c_str(), numStages(), widths.c_str(), layers.c_str(),
                      (long long)parameterCount_, rgb_ ? "RGB" : "BGR", up.c_str(), sigma_,
                      source_.c_str());
}

void EdgeCnn::srcChannels(int imgChannels, int map[3]) const
{
    for (int c = 0; c < 3; ++c) map[c] = imgChannels == 1 ? 0 : (rgb_ ? 2 - c : c);
}

namespace {

void checkImage(const EdgeCnn& net, int type, Size size)
{
    if (CV_MAT_DEPTH(type) != CV_8U || (CV_MAT_CN(type) != 1 && CV_MAT_CN(type) != 3))
        CV_Error(Error::StsBadArg, "opencv_dt: the edge CNN needs an 8UC1 or 8UC3 (BGR) image");
    const int m = net.minImageSize();
    if (size.width < m || size.height < m)
        CV_Error(Error::StsBadSize,
                 cv::format("opencv_dt: %s needs an image of at least %dx%d pixels, got %dx%d",
                            net.info().c_str(), m, m, size.width, size.height));
}

}  // namespace

namespace {

// A buffer for the next layer's output. On the device a fresh one: the previous buffer may still
// be read by a queued kernel. On the host the old one is reused.
inline void freshBuffer(Mat&) {}
inline void freshBuffer(UMat& m)
{
    m = UMat();
}

// The layers with a batch of `n` images (edge_cnn.hpp): the device layers take it, the host
// path runs one image at a time (n == 1).
void conv3(const Mat& in, int cin, const Mat& w, const Mat& b, Mat& out, int n, int)
{
    CV_Assert(n == 1);
    cnn::conv3x3Relu(in, cin, w, b, out);
}
void conv3(const UMat& in, int cin, const UMat& w, const UMat& b, UMat& out, int n, int kernel)
{
    cnn::conv3x3Relu(in, cin, w, b, out, kernel, n);
}
void conv1(const Mat& in, int cin, const Mat& w, const Mat& b, int act, float sigma, Mat& out,
           int n, int)
{
    CV_Assert(n == 1);
    cnn::conv1x1(in, cin, w, b, act, sigma, out);
}
void conv1(const UMat& in, int cin, const UMat& w, const UMat& b, int act, float sigma, UMat& out,
           int n, int imageRows)
{
    cnn::conv1x1(in, cin, w, b, act, sigma, out, n, imageRows);
}
void resize(const Mat& in, int channels, Size size, Mat& out, int n, int)
{
    CV_Assert(n == 1);
    cnn::resizeBilinear(in, channels, size, out);
}
void resize(const UMat& in, int channels, Size size, UMat& out, int n, int imageRows)
{
    cnn::resizeBilinear(in, channels, size, out, n, imageRows);
}

/** The forward pass, written once for both paths (the layers are overloaded on Mat/UMat), on
a batch of N images of the same size and type (the host path: N = 1): input, stages with their
side outputs, fuse + sigmoid + exp, upsampling to the image size (a prior model: fuse +
sigmoid, upsampling, then the classical weights to that power). Maps are NCHW
(edge_cnn.hpp); the sides' 2-map shares of the fuse (NetWeights) hold image n at rows
n * 2S * H. */
/** A prior model's classical weights (EdgeCnn::prior_), or none. */
struct Prior
{
    bool on = false;
    float a = 0, b = 0;
};

template <class M>
void forward(const std::vector<EdgeCnn::Stage>& stages, const NetWeights<M>& nw, int N,
             const M* const imgs[], const int map[3], const float mean[3], float inputScale,
             float sigma, const Prior& prior, int conv3x3Kernel, M* const wHor[], M* const wVert[])
{
    const Size size = imgs[0]->size();
    const Size half((size.width + 1) / 2, (size.height + 1) / 2);
    M x(N * 3 * half.height, half.width, CV_32F), t;
    for (int n = 0; n < N; ++n)
    {
        M xn = x.rowRange(n * 3 * half.height, (n + 1) * 3 * half.height);
        cnn::inputLayer(*imgs[n], map, mean, inputScale, xn);
    }
    // Each side's 2-map share of the fuse (NetWeights), at half resolution: side s of image n at
    // rows (n * S + s) * sideRows.
    const int S = int(stages.size()), sideRows = 2 * half.height;
    M concat(N * S * sideRows, half.width, CV_32F);
    int C = 3;
    for (int s = 0; s < S; ++s)
    {
        if (s > 0)
        {
            cnn::maxPool2(x, N * C, t);
            std::swap(x, t);
        }
        for (size_t l = 0; l < stages[size_t(s)].convs.size(); ++l)
        {
            const auto& wb = nw.convs[size_t(s)][l];
            freshBuffer(t);
            conv3(x, C, wb.first, wb.second, t, N, conv3x3Kernel);
            std::swap(x, t);
            C = stages[size_t(s)].convs[l].cout;
        }
        const auto& side = nw.sides[size_t(s)];
        M dst = concat.rowRange(s * sideRows, (s + 1) * sideRows + (N - 1) * S * sideRows);
        if (s == 0)  // already at half resolution: the resize would be the identity
            conv1(x, C, side.first, side.second, cnn::ACT_NONE, 0.0f, dst, N, S * sideRows);
        else
        {
            M sm;
            conv1(x, C, side.first, side.second, cnn::ACT_NONE, 0.0f, sm, N, 0);
            resize(sm, 2, half, dst, N, S * sideRows);
        }
        freshBuffer(t);
    }
    // W, or a prior model's exponents s (upsampled, then applied to the classical weights).
    M w;
    conv1(concat, 2 * S, nw.fuse.first, nw.fuse.second,
          prior.on ? cnn::ACT_SIGMOID_SCALE : cnn::ACT_SIGMOID_EXP, sigma, w, N, 0);
    for (int n = 0; n < N; ++n)
    {
        wHor[n]->create(size, CV_32F);
        wVert[n]->create(size, CV_32F);
        cnn::resizeBilinear(w.rowRange((2 * n) * half.height, (2 * n + 1) * half.height), 1, size,
                            *wHor[n]);
        cnn::resizeBilinear(w.rowRange((2 * n + 1) * half.height, (2 * n + 2) * half.height), 1,
                            size, *wVert[n]);
        if (prior.on) cnn::priorWeights(*imgs[n], prior.a, prior.b, *wHor[n], *wVert[n]);
    }
}

}  // namespace

void EdgeCnn::edgeWeights(const Mat& img, Mat& wHor, Mat& wVert) const
{
    checkImage(*this, img.type(), img.size());
    int map[3];
    srcChannels(img.channels(), map);
    const Mat* imgs[] = { &img };
    Mat* hor[] = { &wHor };
    Mat* vert[] = { &wVert };
    forward(stages_, *hostWeights_, 1, imgs, map, mean_, inputScale_, sigma_,
            Prior{ prior_, priorA_, priorB_ }, cnn::CONV3X3_AUTO, hor, vert);
}

void EdgeCnn::edgeWeightsPair(const Mat& a, const Mat& b, Mat& wHorA, Mat& wVertA, Mat& wHorB,
                              Mat& wVertB) const
{
    edgeWeights(a, wHorA, wVertA);
    edgeWeights(b, wHorB, wVertB);
}

std::shared_ptr<EdgeCnn::DeviceWeights> EdgeCnn::deviceWeights() const
{
    cv::ocl::Context ctx = cv::ocl::Context::getDefault();
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = device_.find(ctx.ptr());
    if (it != device_.end()) return it->second;
    auto d = std::make_shared<DeviceWeights>();
    d->context = ctx;
    collectWeights(stages_, fuse_, *d);
    device_[ctx.ptr()] = d;
    return d;
}

size_t EdgeCnn::deviceMemoryUsage(void* context) const
{
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = device_.find(context);
    if (it == device_.end()) return 0;
    const DeviceWeights& d = *it->second;
    size_t bytes = 0;
    auto add = [&](const UMat& m) { bytes += m.total() * m.elemSize(); };
    for (const auto& stage : d.convs)
        for (const auto& wb : stage)
        {
            add(wb.first);
            add(wb.second);
        }
    for (const auto& wb : d.sides)
    {
        add(wb.first);
        add(wb.second);
    }
    add(d.fuse.first);
    add(d.fuse.second);
    return bytes;
}

void EdgeCnn::edgeWeights(const UMat& img, UMat& wHor, UMat& wVert, int conv3x3Kernel) const
{
    checkImage(*this, img.type(), img.size());
    const std::shared_ptr<DeviceWeights> dw = deviceWeights();
    int map[3];
    srcChannels(img.channels(), map);
    const UMat* imgs[] = { &img };
    UMat* hor[] = { &wHor };
    UMat* vert[] = { &wVert };
    forward(stages_, *dw, 1, imgs, map, mean_, inputScale_, sigma_,
            Prior{ prior_, priorA_, priorB_ }, conv3x3Kernel, hor, vert);
}

void EdgeCnn::edgeWeightsPair(const UMat& a, const UMat& b, UMat& wHorA, UMat& wVertA, UMat& wHorB,
                              UMat& wVertB, int conv3x3Kernel) const
{
    checkImage(*this, a.type(), a.size());
    if (b.type() != a.type() || b.size() != a.size())
        CV_Error(Error::StsUnmatchedSizes,
                 cv::format("opencv_dt: the edge CNN's batch of two needs images of one size and "
                            "type, got %dx%d and %dx%d",
                            a.cols, a.rows, b.cols, b.rows));
    const std::shared_ptr<DeviceWeights> dw = deviceWeights();
    int map[3];
    srcChannels(a.channels(), map);
    const UMat* imgs[] = { &a, &b };
    UMat* hor[] = { &wHorA, &wHorB };
    UMat* vert[] = { &wVertA, &wVertB };
    forward(stages_, *dw, 2, imgs, map, mean_, inputScale_, sigma_,
            Prior{ prior_, priorA_, priorB_ }, conv3x3Kernel, hor, vert);
}

}}  // namespace cv::dt
