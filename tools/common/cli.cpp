// SPDX-License-Identifier: Apache-2.0
#include "cli.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include <unistd.h>

namespace cv { namespace dt { namespace cli {

namespace {

[[noreturn]] void badFlag(const std::string& name, const std::string& text,
                          const std::string& expected)
{
    CV_Error(Error::StsBadArg, "--" + name + "=" + text + ": expected " + expected);
}

bool writableFolder(const std::filesystem::path& dir)
{
    std::error_code ec;
    return std::filesystem::is_directory(dir, ec) && access(dir.c_str(), W_OK) == 0;
}

}  // namespace

bool parseInt(const std::string& text, int lo, int hi, int& value)
{
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno != 0 || v < lo || v > hi)
        return false;
    value = int(v);
    return true;
}

int intFlag(const CommandLineParser& parser, const std::string& name, int lo, int hi)
{
    const std::string text = parser.get<std::string>(name);
    int v = 0;
    if (!parseInt(text, lo, hi, v))
        badFlag(name, text, cv::format("an integer in [%d, %d]", lo, hi));
    return v;
}

double realFlag(const CommandLineParser& parser, const std::string& name, double lo, double hi)
{
    const std::string text = parser.get<std::string>(name);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(v) ||
        v < lo || v > hi)
        badFlag(name, text, cv::format("a number in [%g, %g]", lo, hi));
    return v;
}

void checkOutputFile(const std::string& path, const std::string& flag)
{
    namespace fs = std::filesystem;
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::error_code ec;
    if (fs::is_directory(p, ec))
        CV_Error(Error::StsBadArg,
                 "--" + flag + "=" + path + ": is a folder; expected a file name");
    if (!writableFolder(dir))
        CV_Error(Error::StsBadArg, "--" + flag + "=" + path + ": the folder " + dir.string() +
                                       " does not exist or is not writable");
}

void prepareOutputFolder(const std::string& dir, const std::string& flag)
{
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (!writableFolder(dir))
        CV_Error(Error::StsBadArg, "--" + flag + "=" + dir +
                                       ": not a writable folder and cannot "
                                       "be created" +
                                       (ec ? " (" + ec.message() + ")" : std::string()));
}

}}}  // namespace cv::dt::cli
