// SPDX-License-Identifier: Apache-2.0
// Header-only helper of the tests and benchmarks: writes safetensors files (8-byte little-endian header length, JSON
// header, tensor data) from float tensors, as F32 or F16. Tests build their own weights files
// with it, and may edit the JSON header before framing to produce malformed files.
#ifndef OPENCV_DT_TEST_SAFETENSORS_WRITER_HPP
#define OPENCV_DT_TEST_SAFETENSORS_WRITER_HPP

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace dttest {

struct StTensor
{
    std::vector<int64_t> shape;
    std::vector<float> values;  //!< row-major, prod(shape) values
    std::string dtype = "F32";  //!< "F32" or "F16" (values are rounded to half when written)
};

using StTensors = std::map<std::string, StTensor>;
using StMetadata = std::map<std::string, std::string>;

/** The JSON header and the data area, before framing. */
struct StParts
{
    nlohmann::json header;
    std::vector<uchar> data;
};

/** Header and data for `tensors` (stored in name order, contiguous) and `metadata`. */
inline StParts safetensorsParts(const StTensors& tensors, const StMetadata& metadata)
{
    StParts p;
    p.header = nlohmann::json::object();
    if (!metadata.empty())
    {
        p.header["__metadata__"] = nlohmann::json::object();
        for (const auto& kv : metadata) p.header["__metadata__"][kv.first] = kv.second;
    }
    for (const auto& kv : tensors)
    {
        const StTensor& t = kv.second;
        size_t n = 1;
        for (int64_t d : t.shape) n *= size_t(d);
        if (n != t.values.size())
            throw std::runtime_error("safetensors writer: shape/values mismatch");
        const size_t begin = p.data.size();
        if (t.dtype == "F16")
        {
            cv::Mat f(1, int(n), CV_32F, const_cast<float*>(t.values.data())), h;
            f.convertTo(h, CV_16F);
            p.data.resize(begin + 2 * n);
            if (n) std::memcpy(p.data.data() + begin, h.data, 2 * n);
        }
        else
        {
            p.data.resize(begin + 4 * n);
            if (n) std::memcpy(p.data.data() + begin, t.values.data(), 4 * n);
        }
        p.header[kv.first] = { { "dtype", t.dtype },
                               { "shape", t.shape },
                               { "data_offsets", { begin, p.data.size() } } };
    }
    return p;
}

/** 8-byte little-endian length, `headerText` (padded with spaces to a multiple of 8), data. */
inline std::vector<uchar> safetensorsFrame(std::string headerText, const std::vector<uchar>& data,
                                           bool pad = true)
{
    if (pad)
        while (headerText.size() % 8) headerText += ' ';
    const uint64_t n = headerText.size();
    std::vector<uchar> out(8 + headerText.size() + data.size());
    for (int i = 0; i < 8; ++i) out[size_t(i)] = uchar((n >> (8 * i)) & 0xff);
    if (!headerText.empty()) std::memcpy(out.data() + 8, headerText.data(), headerText.size());
    if (!data.empty()) std::memcpy(out.data() + 8 + headerText.size(), data.data(), data.size());
    return out;
}

inline std::vector<uchar> safetensorsFrame(const StParts& p)
{
    return safetensorsFrame(p.header.dump(), p.data);
}

inline std::vector<uchar> safetensorsBytes(const StTensors& tensors, const StMetadata& metadata)
{
    return safetensorsFrame(safetensorsParts(tensors, metadata));
}

inline void writeBytes(const std::string& path, const std::vector<uchar>& bytes)
{
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!f) throw std::runtime_error("cannot write " + path);
}

inline void writeSafetensors(const std::string& path, const StTensors& tensors,
                             const StMetadata& metadata)
{
    writeBytes(path, safetensorsBytes(tensors, metadata));
}

}  // namespace dttest

#endif
