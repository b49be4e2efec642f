// SPDX-License-Identifier: Apache-2.0
// stereo_dt_eval: accuracy of cv::dt::StereoDTMatcher next to OpenCV's StereoSGBM / StereoBM.
// See tools/eval/README.md.
#include "cli.hpp"
#include "evaluation.hpp"

#include <opencv2/core/utility.hpp>

#include <fstream>
#include <iostream>

using namespace cv::dt::eval;

// --tables=cropped: the pairs are cropped by this on every side (twice the 8 px frame, so that
// the crop's frame pixels have a full frame of neighbours in the full image).
static constexpr int kCropMargin = 16;

// Writes `text` to `path`, or throws: a results file is never lost silently.
static void writeText(const std::string& path, const std::string& text)
{
    std::ofstream f(path);
    f << text;
    f.close();
    if (!f) CV_Error(cv::Error::StsError, "cannot write " + path);
}

static std::vector<std::string> splitList(const std::string& s)
{
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

int main(int argc, char** argv)
{
    const char* keys =
        "{help h usage ? |      | print this help }"
        "{@dataset       |      | index.json (or its folder), a KITTI 2015/2012 training folder or "
        "a Middlebury 2014 folder; several: comma-separated }"
        "{methods        | dt,dt_builtin,sgbm3way,sgbm,bm | comma-separated: dt (classical "
        "weights), dt_builtin (the model embedded in the library, setWeights(builtinWeights()); "
        "create() defaults to the classical weights), sgbm3way, sgbm, bm (dt_learned is added by "
        "--weights) }"
        "{weights        |      | learned edge-weight model for a second StereoDTMatcher row "
        "(dt_learned) }"
        "{dt-params      |      | settings for every StereoDTMatcher row, name=value, "
        "comma-separated: blockSize, alpha, sigmaSpatial, sigmaColor, dtIterations, medianSize, "
        "disp12MaxDiff, subpixel (0/1), fillSmoothing (0/1), fillSmoothingConfidence (0..1), "
        "executionMode (1: the C++ reference "
        "path) (default: the "
        "matcher's defaults) }"
        "{scenes         |      | comma-separated scene names to keep (default: all) }"
        "{ndisp          | 0    | > 0: disparity range for every scene (default: from the data) }"
        "{kitti-ndisp    | 192  | disparity range for KITTI-layout scenes }"
        "{csv            |      | write every number as CSV }"
        "{json           |      | write every number as JSON }"
        "{out-dir        |      | write per scene and method a colourized disparity and a KITTI "
        "error image }"
        "{tables         | main,breakdown | markdown on stdout, comma-separated: main (density, "
        "bad-t, D1, EPE per region and policy), breakdown (where the errors are: interior, 8 px "
        "border, x < d, occluded, textureless), cropped (each method also run on the pair cropped "
        "by "
        "16 px on every side: the crop's frame pixels scored as interior and as frame) }"
        "{quiet q        |      | no progress on stderr }";
    cv::CommandLineParser parser(argc, argv, keys);
    parser.about(
        "stereo_dt_eval: bad-1/2/3, D1, EPE and density of StereoDTMatcher and OpenCV's matchers");
    if (parser.has("help") || !parser.has("@dataset"))
    {
        parser.printMessage();
        return parser.has("help") ? 0 : 1;
    }
    const std::string datasets = parser.get<std::string>("@dataset");
    std::vector<std::string> ids = splitList(parser.get<std::string>("methods"));
    const std::string weights = parser.has("weights") ? parser.get<std::string>("weights") : "";
    if (!weights.empty() && std::find(ids.begin(), ids.end(), "dt_learned") == ids.end())
    {
        auto it = std::find(ids.begin(), ids.end(), "dt");
        ids.insert(it == ids.end() ? ids.end() : it + 1, "dt_learned");
    }
    EvalOptions opt;
    if (parser.has("scenes")) opt.sceneFilter = splitList(parser.get<std::string>("scenes"));
    if (parser.has("out-dir")) opt.outDir = parser.get<std::string>("out-dir");
    if (!parser.has("quiet")) opt.log = &std::cerr;
    if (!parser.check())
    {
        parser.printErrors();
        return 1;
    }
    try
    {
        bool printMain = false, printBreakdown = false, printCropped = false;
        for (const std::string& t : splitList(parser.get<std::string>("tables")))
        {
            if (t != "main" && t != "breakdown" && t != "cropped")
                CV_Error(cv::Error::StsBadArg,
                         "--tables=" + parser.get<std::string>("tables") +
                             ": expected main, breakdown and/or cropped, comma-separated");
            (t == "main" ? printMain : t == "breakdown" ? printBreakdown : printCropped) = true;
        }
        if (printCropped) opt.cropMargin = kCropMargin;
        opt.ndispOverride = cv::dt::cli::intFlag(parser, "ndisp", 0, 4094);
        const int kittiNdisp = cv::dt::cli::intFlag(parser, "kitti-ndisp", 1, 4094);
        for (const char* flag : { "csv", "json" })
            if (parser.has(flag)) cv::dt::cli::checkOutputFile(parser.get<std::string>(flag), flag);
        if (!opt.outDir.empty()) cv::dt::cli::prepareOutputFolder(opt.outDir, "out-dir");
        std::vector<SceneInfo> scenes;
        for (const auto& d : splitList(datasets))
        {
            auto s = listScenes(d, kittiNdisp);
            scenes.insert(scenes.end(), s.begin(), s.end());
        }
        const DTParams dtParams = parser.has("dt-params")
                                      ? parseDTParams(parser.get<std::string>("dt-params"))
                                      : DTParams();
        const std::vector<Method> methods = makeMethods(ids, weights, std::cerr, dtParams);
        const EvalResult res = evaluateDataset(scenes, methods, opt);
        if (printMain) std::cout << markdownTables(res, methods);
        if (printMain && printBreakdown) std::cout << "\n";
        if (printBreakdown) std::cout << breakdownTable(res);
        if (printCropped) std::cout << croppedTable(res, kCropMargin);
        if (parser.has("csv")) writeText(parser.get<std::string>("csv"), csvTable(res));
        if (parser.has("json"))
            writeText(parser.get<std::string>("json"), toJson(res, methods).dump(1) + "\n");
        if (opt.log)
        {
            cv::Ptr<cv::dt::StereoDTMatcher> m = cv::dt::StereoDTMatcher::create();
            std::cerr << "StereoDTMatcher device: " << m->getDeviceInfo() << "\n";
        }
    }
    catch (const std::exception& e)
    {
        std::cerr << "stereo_dt_eval: " << e.what() << "\n";
        return 2;
    }
    return 0;
}
