// SPDX-License-Identifier: Apache-2.0
#include "dataset.hpp"

#include "cli.hpp"
#include "disparity_io.hpp"
#include "metrics.hpp"

#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace cv { namespace dt { namespace eval {

namespace {

const int MAX_NDISP = 4094;  // the evaluation tool's --ndisp range

// ndisp_suggested of one index.json entry: 0 when absent (the tool's default range applies).
int indexNdisp(const nlohmann::json& e, const std::string& where)
{
    if (!e.contains("ndisp_suggested")) return 0;
    const nlohmann::json& v = e["ndisp_suggested"];
    if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > MAX_NDISP)
        CV_Error(Error::StsParseError, where + ": ndisp_suggested " + v.dump() +
                                           ": expected an integer in [1, " +
                                           std::to_string(MAX_NDISP) + "]");
    return v.get<int>();
}

}  // namespace

DatasetLayout detectDatasetLayout(const std::string& dir)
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

std::vector<SceneInfo> listIndexScenes(const std::string& path)
{
    namespace fs = std::filesystem;
    fs::path file(path);
    if (fs::is_directory(file)) file /= "index.json";
    const fs::path root = file.parent_path();
    std::ifstream in(file);
    if (!in) CV_Error(Error::StsError, "cannot open " + file.string());
    const nlohmann::json j = nlohmann::json::parse(in);
    const std::string where = file.string();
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
        if (!str(e, "gt_right").empty()) s.gtRight = (root / str(e, "gt_right")).string();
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
        s.ndisp = indexNdisp(e, where + " scene " + s.dataset + "/" + s.scene);
        out.push_back(s);
    }
    return out;
}

std::vector<SceneInfo> listKittiScenes(const std::string& dir, int ndisp)
{
    namespace fs = std::filesystem;
    const fs::path root(dir);
    const bool k15 = fs::is_directory(root / "disp_occ_0");
    const std::string occ = k15 ? "disp_occ_0" : "disp_occ", noc = k15 ? "disp_noc_0" : "disp_noc";
    std::string l = k15 ? "image_2" : "colored_0", r = k15 ? "image_3" : "colored_1";
    int channels = 3;
    if (!k15 && !fs::is_directory(root / l))
    {
        l = "image_0";
        r = "image_1";
        channels = 1;
    }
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

int calibNdisp(const std::string& path)
{
    std::ifstream calib(path);
    std::string line;
    int ndisp = 0;
    while (std::getline(calib, line))
    {
        if (line.rfind("ndisp=", 0) != 0) continue;
        std::string text = line.substr(6);
        text.erase(text.find_last_not_of(" \t\r") + 1);  // trailing blanks, CRLF files
        if (!cli::parseInt(text, 1, MAX_NDISP, ndisp))
            CV_Error(Error::StsParseError, path + ": '" + line +
                                               "': expected ndisp=N, a positive "
                                               "integer (at most " +
                                               std::to_string(MAX_NDISP) + ")");
    }
    return ndisp;
}

std::vector<SceneInfo> listMiddlebury2014Scenes(const std::string& dir)
{
    namespace fs = std::filesystem;
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_directory() && fs::exists(e.path() / "im0.png") &&
            fs::exists(e.path() / "disp0GT.pfm"))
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

std::vector<SceneInfo> listScenes(const std::string& path, int kittiNdisp)
{
    switch (detectDatasetLayout(path))
    {
    case LAYOUT_INDEX: return listIndexScenes(path);
    case LAYOUT_KITTI: return listKittiScenes(path, kittiNdisp);
    case LAYOUT_MB2014: return listMiddlebury2014Scenes(path);
    default: CV_Error(Error::StsError, "unknown dataset layout: " + path);
    }
}

namespace {

// The "noc" mask of a scene (CV_8U, != 0 = non-occluded), empty when the data has none.
Mat loadNocMask(const SceneInfo& s)
{
    if (!s.gtNoc.empty()) return gtMask(readDisparityGT(s.gtNoc, s.gtFormat, s.gtScale));
    if (s.nocMask.empty()) return Mat();
    const Mat m = imread(s.nocMask, IMREAD_GRAYSCALE);
    if (m.empty()) CV_Error(Error::StsError, "cannot read " + s.nocMask);
    if (s.nocMaskIsOcclusion) return m == 0;
    return s.nocMaskStrict255 ? Mat(m == 255) : Mat(m != 0);
}

}  // namespace

SceneData loadScene(const SceneInfo& s)
{
    SceneData d;
    const int flag = s.channels == 1 ? IMREAD_GRAYSCALE : IMREAD_COLOR;  // IMREAD_COLOR drops alpha
    d.left = imread(s.left, flag);
    d.right = imread(s.right, flag);
    if (d.left.empty() || d.right.empty())
        CV_Error(Error::StsError, "cannot read " + s.left + " / " + s.right);
    d.gt = readDisparityGT(s.gt, s.gtFormat, s.gtScale);
    if (d.gt.size() != d.left.size()) CV_Error(Error::StsError, "GT size differs: " + s.gt);
    if (!s.gtRight.empty())
    {
        d.gtRight = readDisparityGT(s.gtRight, gtFormatOf(s.gtRight), s.gtScale);
        if (d.gtRight.size() != d.left.size())
            CV_Error(Error::StsError, "GT size differs: " + s.gtRight);
    }
    d.noc = loadNocMask(s);
    if (s.nocMaskIsOcclusion) d.occ = d.noc == 0;
    return d;
}

}}}  // namespace cv::dt::eval
