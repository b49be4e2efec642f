// SPDX-License-Identifier: Apache-2.0
// Command-line hygiene shared by the sample and the evaluation tool: numbers parsed strictly
// (cv::CommandLineParser takes "64abc" as 64) and output paths checked before the work.
#ifndef OPENCV_DT_TOOLS_CLI_HPP
#define OPENCV_DT_TOOLS_CLI_HPP

#include <opencv2/core/utility.hpp>

#include <string>

namespace cv { namespace dt { namespace cli {

/** `text` as an int in [lo, hi], strictly: the whole text must be the number (no sign-only, no
trailing characters, no overflow). Returns false instead of throwing, so that each caller words
its own message. */
bool parseInt(const std::string& text, int lo, int hi, int& value);

/** The value of --name as an int in [lo, hi], parsed by parseInt(); throws a cv::Exception
saying the flag, its text and what is expected. */
int intFlag(const CommandLineParser& parser, const std::string& name, int lo, int hi);

/** The value of --name as a finite double in [lo, hi], parsed like intFlag. */
double realFlag(const CommandLineParser& parser, const std::string& name, double lo, double hi);

/** Throws unless `path`'s folder exists and is writable (the file itself may be missing):
checked before a long run, so that its results are not lost. `flag` names the option. */
void checkOutputFile(const std::string& path, const std::string& flag);

/** Throws unless `dir` is a writable folder or can be created (then creates it). */
void prepareOutputFolder(const std::string& dir, const std::string& flag);

}}}  // namespace cv::dt::cli

#endif
