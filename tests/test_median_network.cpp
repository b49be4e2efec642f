// SPDX-License-Identifier: Apache-2.0
// The sorting networks of the median and fill kernels (cl/lr_check.cl) sort every input: by the 0-1
// principle it suffices that they sort all 2^n inputs of zeros and ones, checked 64 at a time
// (bit b of word i is input 64*i + b). The kernel's result then equals the reference's.
#include "ocl/embedded_kernels.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <regex>
#include <string>
#include <utility>
#include <vector>

namespace {

std::vector<std::pair<int, int>> network(const char* name)
{
    std::string src;
    for (const auto& k : cv::dt::ocl::embeddedKernels())
        if (std::string(k.file) == "lr_check") src = k.source;
    const size_t at = src.find(std::string("#define ") + name);
    EXPECT_NE(at, std::string::npos) << name;
    if (at == std::string::npos) return {};
    // The macro runs until the first line that does not end with a backslash.
    size_t end = at;
    while ((end = src.find('\n', end + 1)) != std::string::npos && src[end - 1] == '\\')
    {}
    const std::string body = src.substr(at, end - at);
    std::vector<std::pair<int, int>> pairs;
    const std::regex cs("CS\\((\\d+),(\\d+)\\)");
    for (auto it = std::sregex_iterator(body.begin(), body.end(), cs); it != std::sregex_iterator();
         ++it)
        pairs.emplace_back(std::stoi((*it)[1]), std::stoi((*it)[2]));
    return pairs;
}

// True when the network sorts (ascending) every 0/1 vector of length n.
bool sortsAllZeroOne(const std::vector<std::pair<int, int>>& net, int n)
{
    const uint64_t total = uint64_t(1) << n;
    std::vector<uint64_t> v(static_cast<size_t>(n));
    for (uint64_t base = 0; base < total; base += 64)
    {
        // Lane b of word j is bit j of input base + b (inputs below 64 fill the low lanes).
        for (int j = 0; j < n; ++j)
        {
            uint64_t w = 0;
            for (int b = 0; b < 64 && base + b < total; ++b) w |= ((base + b) >> j & 1) << b;
            v[size_t(j)] = w;
        }
        for (const auto& c : net)
        {
            const uint64_t a = v[size_t(c.first)], b = v[size_t(c.second)];
            v[size_t(c.first)] = a & b;   // min
            v[size_t(c.second)] = a | b;  // max
        }
        for (int j = 0; j + 1 < n; ++j)
            if (v[size_t(j)] & ~v[size_t(j + 1)]) return false;  // a 1 below a 0
    }
    return true;
}

}  // namespace

TEST(MedianNetwork, EveryNetworkSortsEveryInput)
{
    for (const auto& c : { std::make_pair("MEDIAN_NET_9", 9), std::make_pair("MEDIAN_NET_25", 25),
                           std::make_pair("FILL_NET_16", 16) })
    {
        const auto net = network(c.first);
        ASSERT_FALSE(net.empty()) << c.first;
        for (const auto& p : net) ASSERT_TRUE(p.first < p.second && p.second < c.second) << c.first;
        EXPECT_TRUE(sortsAllZeroOne(net, c.second)) << c.first;
        // A network with one comparator dropped no longer sorts: the check is not vacuous.
        auto broken = net;
        broken.pop_back();
        EXPECT_FALSE(sortsAllZeroOne(broken, c.second)) << c.first;
    }
}
