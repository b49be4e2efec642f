// SPDX-License-Identifier: Apache-2.0
// Test helper, header-only: reads the safetensors files the trainer writes
// (tools/train/opencv_dt_train/safetensors_io.py), e.g. the golden outputs of
// tests/data/golden. F32 -> CV_32F, U8 -> CV_8U, I32 -> CV_32S. The tests' own files, so a
// malformed one is a test failure (std::runtime_error), not a validated input.
#ifndef OPENCV_DT_TEST_SAFETENSORS_READER_HPP
#define OPENCV_DT_TEST_SAFETENSORS_READER_HPP

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace dttest {

struct StRead
{
    std::vector<int64_t> shape;
    cv::Mat values;  //!< 1 x prod(shape), continuous

    /** Plane k of a [K, H, W] tensor, or the whole [H, W] tensor (k = 0), as an H x W view. A
    [H, W, C] uint8 tensor (an image) becomes an H x W Mat of C channels. */
    cv::Mat plane(int k = 0) const
    {
        const size_t n = shape.size();
        if (n == 3 && values.depth() == CV_8U) return values.reshape(int(shape[2]), int(shape[0]));
        const int h = int(shape[n - 2]), w = int(shape[n - 1]);
        return values.colRange(k * h * w, (k + 1) * h * w).reshape(1, h);
    }
};

struct StFile
{
    std::map<std::string, StRead> tensors;
    std::map<std::string, std::string> metadata;

    const StRead& at(const std::string& name) const
    {
        auto it = tensors.find(name);
        if (it == tensors.end()) throw std::runtime_error("safetensors reader: no tensor " + name);
        return it->second;
    }
};

inline StFile readSafetensors(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("safetensors reader: cannot open " + path);
    std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (bytes.size() < 8) throw std::runtime_error("safetensors reader: short file " + path);
    uint64_t n = 0;
    for (int i = 7; i >= 0; --i) n = (n << 8) | uint8_t(bytes[size_t(i)]);
    if (8 + n > bytes.size()) throw std::runtime_error("safetensors reader: bad header " + path);
    const nlohmann::json header =
        nlohmann::json::parse(bytes.begin() + 8, bytes.begin() + 8 + long(n));
    const char* data = bytes.data() + 8 + n;
    StFile out;
    for (const auto& kv : header.items())
    {
        if (kv.key() == "__metadata__")
        {
            for (const auto& m : kv.value().items())
                out.metadata[m.key()] = m.value().get<std::string>();
            continue;
        }
        const std::string dtype = kv.value().at("dtype");
        const int type = dtype == "F32"   ? CV_32F
                         : dtype == "U8"  ? CV_8U
                         : dtype == "I32" ? CV_32S
                                          : -1;
        if (type < 0) throw std::runtime_error("safetensors reader: dtype " + dtype);
        StRead t;
        t.shape = kv.value().at("shape").get<std::vector<int64_t>>();
        int64_t count = 1;
        for (int64_t d : t.shape) count *= d;
        const auto offs = kv.value().at("data_offsets").get<std::vector<uint64_t>>();
        t.values.create(1, int(count), type);
        if (offs[1] - offs[0] != count * t.values.elemSize() || 8 + n + offs[1] > bytes.size())
            throw std::runtime_error("safetensors reader: size of " + kv.key());
        std::memcpy(t.values.data, data + offs[0], offs[1] - offs[0]);
        out.tensors[kv.key()] = t;
    }
    return out;
}

}  // namespace dttest

#endif
