// SPDX-License-Identifier: Apache-2.0
// Helpers of the sample's tests: a temporary folder, text files, and a PLY reader written from
// the format's definition (independent of the writer under test).
#ifndef OPENCV_DT_TESTS_SAMPLE_TEST_UTIL_HPP
#define OPENCV_DT_TESTS_SAMPLE_TEST_UTIL_HPP

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace sampletest {

/** A fresh folder named after the running test, removed at the end. */
class TempDir
{
public:
    TempDir()
    {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        path_ = std::filesystem::temp_directory_path() /
                ("opencv_dt_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
                 std::to_string(::getpid()));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempDir() { std::filesystem::remove_all(path_); }
    std::string operator/(const std::string& name) const { return (path_ / name).string(); }

private:
    std::filesystem::path path_;
};

inline std::string writeText(const std::string& path, const std::string& text)
{
    std::ofstream(path) << text;
    return path;
}

/** A binary little-endian PLY of vertices (x, y, z float; red, green, blue uchar). */
struct Ply
{
    std::vector<std::string> header;  //!< lines from "ply" to "end_header"
    int vertices = -1;                //!< "element vertex N"
    std::vector<cv::Vec3f> points;
    std::vector<cv::Vec3b> rgb;
    size_t trailingBytes = 0;  //!< bytes after the vertices (none in a vertex-only file)
};

inline Ply readPly(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    Ply ply;
    std::string line;
    while (std::getline(in, line))
    {
        ply.header.push_back(line);
        std::istringstream words(line);
        std::string a, b;
        words >> a >> b;
        if (a == "element" && b == "vertex") words >> ply.vertices;
        if (line == "end_header") break;
    }
    for (int i = 0; i < ply.vertices && in; ++i)
    {
        char buf[15];
        in.read(buf, sizeof buf);
        cv::Vec3f p;
        std::memcpy(p.val, buf, 12);  // little-endian floats on this (x86/ARM) host
        ply.points.push_back(p);
        ply.rgb.push_back(cv::Vec3b(uchar(buf[12]), uchar(buf[13]), uchar(buf[14])));
    }
    const std::streampos at = in.tellg();
    in.seekg(0, std::ios::end);
    ply.trailingBytes = size_t(in.tellg() - at);
    return ply;
}

/** Runs a shell command; its stdout and stderr go to `log`, returned with the exit status. */
inline int runCommand(const std::string& command, const std::string& log, std::string& output)
{
    const int status = std::system((command + " > " + log + " 2>&1").c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    output = ss.str();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace sampletest

#endif
