// opencv_dt evaluation: dataset loading (header-only; OpenCV imgcodecs + nlohmann_json).
//
// Three layouts (detectDatasetLayout):
// - INDEX: a folder holding index.json (format of data/README.md: left, right, gt, gt_noc,
//   gt_format png|pgm|pfm, gt_scale, invalid "0"|"inf", masks {mask_nonocc: 255 = evaluated,
//   occ_left: 255 = occluded}, channels, ndisp_suggested); paths relative to the folder.
// - KITTI: KITTI 2015 (image_2, image_3, disp_occ_0, disp_noc_0) or 2012 (colored_0/colored_1 or
//   image_0/image_1, disp_occ, disp_noc) training folder; GT 16-bit PNG / 256, 0 = no GT.
//   Scenes are the *_10.png files of the occ GT folder.
// - MB2014: Middlebury 2014 folder of scene folders with im0.png, im1.png, disp0GT.pfm (inf = no
//   GT), calib.txt (ndisp=...), optional mask0nocc.png (255 = non-occluded).
#ifndef OPENCV_DT_EVAL_DATASET_HPP
#define OPENCV_DT_EVAL_DATASET_HPP

#include "../common/disparity_io.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace cv {
namespace dt {
namespace eval {

/** One stereo pair with ground truth; images are loaded lazily by loadScene(). */
struct SceneInfo
{
    std::string dataset, scene;
    std::string left, right;   //!< absolute or cwd-relative paths
    std::string gt;            //!< GT disparity of the left view (all pixels with GT)
    std::string gtFormat;      //!< "png", "pgm" or "pfm"
    double gtScale = 1.0;      //!< stored value / gtScale = disparity in px
    std::string gtNoc;         //!< optional GT restricted to non-occluded pixels (KITTI)
    std::string nocMask;       //!< optional mask file
    bool nocMaskIsOcclusion = false;  //!< mask file marks occluded pixels (255) instead of evaluated
    bool nocMaskStrict255 = false;    //!< only value 255 is "non-occluded" (Middlebury 2014: 128 = occ)
    int channels = 3;          //!< 1: read the images as grayscale
    int ndisp = 0;             //!< disparity search range [0, ndisp) that covers the GT
};

/** A loaded scene. gt is CV_32F (px; non-finite or 0 = no GT). noc is empty or CV_8U (!= 0 =
non-occluded pixel to evaluate in the "noc" region). */
struct SceneData
{
    Mat left, right, gt, noc;
};

enum DatasetLayout
{
    LAYOUT_UNKNOWN = 0,
    LAYOUT_INDEX = 1,
    LAYOUT_KITTI = 2,
    LAYOUT_MB2014 = 3
};

inline DatasetLayout detectDatasetLayout(const std::string& dir)
{
    namespace fs = std::filesystem;
    const fs::path p(dir);
    if (fs::is_regular_file(p) && p.extension() == ".json") return LAYOUT_INDEX;
    if (fs::exists(p / "index.json")) return LAYOUT_INDEX;
    if (fs::is_directory(p / "disp_occ_0") || fs::is_directory(p / "disp_occ")) return LAYOUT_KITTI;
    if (fs::is_directory(p))
        for (const auto& e : fs::directory_iterator(p))
            if (e.is_directory() && fs::exists(e.path() / "im0.png") &&
                fs::exists(e.path() / "disp0GT.pfm"))
                return LAYOUT_MB2014;
    return LAYOUT_UNKNOWN;
}

/** Scenes of an index.json (`path` = the file or its folder). */
inline std::vector<SceneInfo> listIndexScenes(const std::string& path)
{
    namespace fs = std::filesystem;
    fs::path file(path);
    if (fs::is_directory(file)) file /= "index.json";
    const fs::path root = file.parent_path();
    std::ifstream in(file);
    if (!in) CV_Error(Error::StsError, "cannot open " + file.string());
    const nlohmann::json j = nlohmann::json::parse(in);
    auto str = [](const nlohmann::json& e, const char* k) {
        return e.contains(k) && e[k].is_string() ? e[k].get<std::string>() : std::string();
    };
    std::vector<SceneInfo> out;
    for (const auto& e : j)
    {
        SceneInfo s;
        s.dataset = str(e, "dataset");
        s.scene = str(e, "scene");
        s.left = (root / str(e, "left")).string();
        s.right = (root / str(e, "right")).string();
        s.gt = (root / str(e, "gt")).string();
        s.gtFormat = str(e, "gt_format");
        s.gtScale = e.value("gt_scale", 1.0);
        if (!str(e, "gt_noc").empty()) s.gtNoc = (root / str(e, "gt_noc")).string();
        if (e.contains("masks") && e["masks"].is_object())
        {
            const auto& m = e["masks"];
            if (m.contains("mask_nonocc"))
                s.nocMask = (root / m["mask_nonocc"].get<std::string>()).string();
            else if (m.contains("occ_left"))
            {
                s.nocMask = (root / m["occ_left"].get<std::string>()).string();
                s.nocMaskIsOcclusion = true;
            }
        }
        s.channels = e.value("channels", 3) == 1 ? 1 : 3;
        s.ndisp = e.value("ndisp_suggested", 0);
        out.push_back(s);
    }
    return out;
}

/** KITTI 2015 / 2012 training folder. ndisp: the search range given to every scene. */
inline std::vector<SceneInfo> listKittiScenes(const std::string& dir, int ndisp)
{
    namespace fs = std::filesystem;
    const fs::path root(dir);
    const bool k15 = fs::is_directory(root / "disp_occ_0");
    const std::string occ = k15 ? "disp_occ_0" : "disp_occ", noc = k15 ? "disp_noc_0" : "disp_noc";
    std::string l = k15 ? "image_2" : "colored_0", r = k15 ? "image_3" : "colored_1";
    int channels = 3;
    if (!k15 && !fs::is_directory(root / l)) { l = "image_0"; r = "image_1"; channels = 1; }
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(root / occ))
    {
        const std::string n = e.path().filename().string();
        if (n.size() > 7 && n.substr(n.size() - 7) == "_10.png") names.push_back(n);
    }
    std::sort(names.begin(), names.end());
    std::vector<SceneInfo> out;
    for (const auto& n : names)
    {
        SceneInfo s;
        s.dataset = k15 ? "kitti2015" : "kitti2012";
        s.scene = n.substr(0, n.size() - 4);
        s.left = (root / l / n).string();
        s.right = (root / r / n).string();
        s.gt = (root / occ / n).string();
        if (fs::exists(root / noc / n)) s.gtNoc = (root / noc / n).string();
        s.gtFormat = "png";
        s.gtScale = 256.0;
        s.channels = channels;
        s.ndisp = ndisp;
        out.push_back(s);
    }
    return out;
}

/** The ndisp= line of a Middlebury calib.txt, 0 when there is none (the default applies);
throws when it is not a positive integer. */
inline int calibNdisp(const std::string& path)
{
    std::ifstream calib(path);
    std::string line;
    int ndisp = 0;
    while (std::getline(calib, line))
    {
        if (line.rfind("ndisp=", 0) != 0) continue;
        const std::string text = line.substr(6);
        char* end = nullptr;
        const long v = std::strtol(text.c_str(), &end, 10);
        const char* last = text.c_str() + text.size();
        const bool tail = std::all_of(static_cast<const char*>(end), last, [](char c) { return std::isspace(uchar(c)) != 0; });
        if (end == text.c_str() || !tail || v <= 0 || v > 4094)
            CV_Error(Error::StsParseError,
                     path + ": '" + line + "': expected ndisp=N, a positive integer (at most 4094)");
        ndisp = int(v);
    }
    return ndisp;
}

/** Middlebury 2014 folder (scene folders with im0.png, im1.png, disp0GT.pfm, calib.txt). */
inline std::vector<SceneInfo> listMiddlebury2014Scenes(const std::string& dir)
{
    namespace fs = std::filesystem;
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_directory() && fs::exists(e.path() / "im0.png") && fs::exists(e.path() / "disp0GT.pfm"))
            dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    std::vector<SceneInfo> out;
    for (const auto& d : dirs)
    {
        SceneInfo s;
        s.dataset = "middlebury2014";
        s.scene = d.filename().string();
        s.left = (d / "im0.png").string();
        s.right = (d / "im1.png").string();
        s.gt = (d / "disp0GT.pfm").string();
        s.gtFormat = "pfm";
        if (fs::exists(d / "mask0nocc.png"))
        {
            s.nocMask = (d / "mask0nocc.png").string();
            s.nocMaskStrict255 = true;
        }
        s.ndisp = calibNdisp((d / "calib.txt").string());
        out.push_back(s);
    }
    return out;
}

/** Lists the scenes of any supported layout; throws on an unknown one.
@param kittiNdisp search range for KITTI scenes (KITTI has no per-scene value). */
inline std::vector<SceneInfo> listScenes(const std::string& path, int kittiNdisp = 192)
{
    switch (detectDatasetLayout(path))
    {
    case LAYOUT_INDEX: return listIndexScenes(path);
    case LAYOUT_KITTI: return listKittiScenes(path, kittiNdisp);
    case LAYOUT_MB2014: return listMiddlebury2014Scenes(path);
    default: CV_Error(Error::StsError, "unknown dataset layout: " + path);
    }
}

inline SceneData loadScene(const SceneInfo& s)
{
    SceneData d;
    const int flag = s.channels == 1 ? IMREAD_GRAYSCALE : IMREAD_COLOR;  // IMREAD_COLOR drops alpha
    d.left = imread(s.left, flag);
    d.right = imread(s.right, flag);
    if (d.left.empty() || d.right.empty())
        CV_Error(Error::StsError, "cannot read " + s.left + " / " + s.right);
    d.gt = readDisparityGT(s.gt, s.gtFormat, s.gtScale);
    if (d.gt.size() != d.left.size()) CV_Error(Error::StsError, "GT size differs: " + s.gt);
    if (!s.gtNoc.empty())
    {
        const Mat noc = readDisparityGT(s.gtNoc, s.gtFormat, s.gtScale);
        d.noc = Mat(noc.size(), CV_8UC1);
        for (int y = 0; y < noc.rows; ++y)
            for (int x = 0; x < noc.cols; ++x)
            {
                const float v = noc.at<float>(y, x);
                d.noc.at<uchar>(y, x) = std::isfinite(v) && v > 0 ? 255 : 0;
            }
    }
    else if (!s.nocMask.empty())
    {
        const Mat m = imread(s.nocMask, IMREAD_GRAYSCALE);
        if (m.empty()) CV_Error(Error::StsError, "cannot read " + s.nocMask);
        if (s.nocMaskIsOcclusion)
            d.noc = m == 0;
        else if (s.nocMaskStrict255)
            d.noc = m == 255;
        else
            d.noc = m != 0;
    }
    return d;
}

}  // namespace eval
}  // namespace dt
}  // namespace cv

#endif
