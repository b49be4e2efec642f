// SPDX-License-Identifier: Apache-2.0
// opencv_dt evaluation: runs the matchers over a dataset and formats the results (header-only;
// used by stereo_dt_eval and by tests/test_eval_metrics.cpp).
#ifndef OPENCV_DT_EVAL_EVALUATION_HPP
#define OPENCV_DT_EVAL_EVALUATION_HPP

#include "dataset.hpp"
#include "error_regions.hpp"
#include "metrics.hpp"
#include "opencv_matchers.hpp"

#include <opencv_dt/stereo_dt_matcher.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace cv { namespace dt { namespace eval {

/** A method under evaluation. run() gets the scene's images (8UC1 or 8UC3 BGR) and the scene's
disparity range [0, ndisp) and returns a CV_32F disparity map (non-finite = no disparity). */
struct Method
{
    std::string
        id;  //!< short name used in the tables: dt, dt_builtin, dt_learned, sgbm3way, sgbm, bm
    std::string params;  //!< human-readable parameter description
    std::function<Mat(const Mat& left, const Mat& right, int ndisp)> run;
};

/** Loads the learned edge-weight model (--weights) into `m` with StereoDTMatcher::setWeights();
returns false with the reason when the file cannot be used. */
inline bool configureLearnedWeights(const Ptr<StereoDTMatcher>& m, const std::string& file,
                                    std::string& why)
{
    try
    {
        m->setWeights(file);
        return true;
    }
    catch (const std::exception& e)
    {
        why = e.what();
        return false;
    }
}

/** Settings for every StereoDTMatcher row (stereo_dt_eval --dt-params), in the order given:
(setting, value) pairs, the settings named as in StereoDTMatcher's setters. */
using DTParams = std::vector<std::pair<std::string, double>>;

/** The settings --dt-params knows, each with the setter it calls (which checks the range). */
inline const std::map<std::string, std::function<void(StereoDTMatcher&, double)>>& dtSetters()
{
    static const std::map<std::string, std::function<void(StereoDTMatcher&, double)>> setters = {
        { "blockSize", [](StereoDTMatcher& m, double v) { m.setBlockSize(int(v)); } },
        { "alpha", [](StereoDTMatcher& m, double v) { m.setAlpha(v); } },
        { "sigmaSpatial", [](StereoDTMatcher& m, double v) { m.setSigmaSpatial(v); } },
        { "sigmaColor", [](StereoDTMatcher& m, double v) { m.setSigmaColor(v); } },
        { "dtIterations", [](StereoDTMatcher& m, double v) { m.setDTIterations(int(v)); } },
        { "medianSize", [](StereoDTMatcher& m, double v) { m.setMedianSize(int(v)); } },
        { "disp12MaxDiff", [](StereoDTMatcher& m, double v) { m.setDisp12MaxDiff(int(v)); } },
        { "subpixel", [](StereoDTMatcher& m, double v) { m.setSubpixel(v != 0); } },
        { "fillSmoothing", [](StereoDTMatcher& m, double v) { m.setFillSmoothing(v != 0); } },
        { "fillSmoothingConfidence",
          [](StereoDTMatcher& m, double v) { m.setFillSmoothingConfidence(v); } },
        { "executionMode", [](StereoDTMatcher& m, double v) { m.setExecutionMode(int(v)); } },
    };
    return setters;
}

/** "name=value,..." as DTParams; throws a cv::Exception naming the item when a name is unknown
or a value is not a finite number (integer settings: not an integer). */
inline DTParams parseDTParams(const std::string& spec)
{
    DTParams out;
    std::stringstream ss(spec);
    std::string item;
    std::string names;
    for (const auto& s : dtSetters()) names += (names.empty() ? "" : ", ") + s.first;
    while (std::getline(ss, item, ','))
    {
        const size_t eq = item.find('=');
        const std::string name = item.substr(0, eq);
        if (eq == std::string::npos || !dtSetters().count(name))
            CV_Error(Error::StsBadArg,
                     "--dt-params: '" + item + "': expected name=value, name " + "one of " + names);
        const std::string text = item.substr(eq + 1);
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool isInt = name != "alpha" && name != "sigmaSpatial" && name != "sigmaColor" &&
                           name != "fillSmoothingConfidence";
        if (text.empty() || *end != '\0' || !std::isfinite(v) || (isInt && v != std::floor(v)) ||
            std::fabs(v) > 1e9)
            CV_Error(Error::StsBadArg, "--dt-params: '" + item + "': expected a finite " +
                                           (isInt ? "integer" : "number") + " after '='");
        out.emplace_back(name, v);
    }
    return out;
}

/** `params` as "name=value,..." (the --dt-params syntax). */
inline std::string formatDTParams(const DTParams& params)
{
    std::ostringstream s;
    for (size_t i = 0; i < params.size(); ++i)
        s << (i ? "," : "") << params[i].first << "=" << params[i].second;
    return s.str();
}

/** Applies `params` through the setters, which throw on values out of range. */
inline void applyDTParams(StereoDTMatcher& m, const DTParams& params)
{
    for (const auto& p : params) dtSetters().at(p.first)(m, p.second);
}

/** cv::dt::StereoDTMatcher with its default parameters, then `params`, and the edge weights
`weights` (StereoDTMatcher::create(ndisp, weights): "" = classical,
StereoDTMatcher::builtinWeights() = the built-in model; numDisparities = the scene's ndisp, any
value). */
inline Method makeDTMethod(const std::string& id, const std::string& weights,
                           const DTParams& params = {})
{
    Method m;
    m.id = id;
    const Ptr<StereoDTMatcher> d = StereoDTMatcher::create(128, weights);
    applyDTParams(*d, params);
    std::ostringstream p;
    p << (params.empty() ? "StereoDTMatcher defaults, " : "StereoDTMatcher, ")
      << d->getWeightsInfo() << ": blockSize " << d->getBlockSize() << ", alpha " << d->getAlpha()
      << ", DT iterations " << d->getDTIterations() << ", median " << d->getMedianSize()
      << ", subpixel " << d->getSubpixel() << ", disp12MaxDiff " << d->getDisp12MaxDiff()
      << " (LR check + fill, fill smoothing " << d->getFillSmoothing() << ", below confidence "
      << d->getFillSmoothingConfidence() << "), speckle " << d->getSpeckleWindowSize() << "/"
      << d->getSpeckleRange() << "; numDisparities = scene ndisp; BGR input";
    m.params = p.str();
    m.run = [weights, params](const Mat& l, const Mat& r, int ndisp) {
        Ptr<StereoDTMatcher> s = StereoDTMatcher::create(ndisp, weights);
        applyDTParams(*s, params);
        Mat disp;
        s->compute(l, r, disp);
        return toFloatDisparity(disp, 0);
    };
    return m;
}

/** StereoDTMatcher with the learned model and `params`; empty `run` when unsupported (see
`why`). */
inline Method makeDTLearnedMethod(const std::string& file, std::string& why,
                                  const DTParams& params = {})
{
    Method m;
    m.id = "dt_learned";
    m.params = (params.empty() ? "StereoDTMatcher defaults"
                               : "StereoDTMatcher " + formatDTParams(params)) +
               " + learned weights " + file;
    const Ptr<StereoDTMatcher> probe = StereoDTMatcher::create();
    if (!configureLearnedWeights(probe, file, why)) return m;
    applyDTParams(*probe, params);
    m.params += " (" + probe->getWeightsInfo() + ")";
    m.run = [file, params](const Mat& l, const Mat& r, int ndisp) {
        Ptr<StereoDTMatcher> s = StereoDTMatcher::create(ndisp, 0);
        std::string w;
        configureLearnedWeights(s, file, w);
        applyDTParams(*s, params);
        Mat disp;
        s->compute(l, r, disp);
        return toFloatDisparity(disp, 0);
    };
    return m;
}

/** OpenCV StereoSGBM (mode MODE_SGBM_3WAY or MODE_SGBM), parameters of createSGBM(). */
inline Method makeSGBMMethod(int mode)
{
    Method m;
    m.id = mode == StereoSGBM::MODE_SGBM_3WAY ? "sgbm3way" : "sgbm";
    m.params = std::string(mode == StereoSGBM::MODE_SGBM_3WAY ? "MODE_SGBM_3WAY" : "MODE_SGBM") +
               ": blockSize 5, P1 = 8*cn*25, P2 = 32*cn*25, preFilterCap 63, uniquenessRatio 10, "
               "speckleWindowSize 100, speckleRange 2 (px), disp12MaxDiff 1; numDisparities = "
               "scene ndisp rounded up to a multiple of 16; BGR input (gray for gray scenes)";
    m.run = [mode](const Mat& l, const Mat& r, int ndisp) {
        Ptr<StereoSGBM> s = createSGBM(mode, ndisp, l.channels());
        Mat disp;
        s->compute(l, r, disp);
        return toFloatDisparity(disp, 0);
    };
    return m;
}

/** OpenCV StereoBM on grayscale images. */
inline Method makeBMMethod()
{
    Method m;
    m.id = "bm";
    m.params =
        "StereoBM: grayscale input, blockSize 15, preFilter XSOBEL cap 31, textureThreshold 10, "
        "uniquenessRatio 15, speckleWindowSize 100, speckleRange 32 (= 2 px; BM's range is in "
        "1/16 px), disp12MaxDiff 1; numDisparities = scene ndisp rounded up to a multiple of 16";
    m.run = [](const Mat& l, const Mat& r, int ndisp) {
        Mat gl = l, gr = r;
        if (l.channels() == 3)
        {
            cvtColor(l, gl, COLOR_BGR2GRAY);
            cvtColor(r, gr, COLOR_BGR2GRAY);
        }
        Ptr<StereoBM> s = createBM(ndisp);
        Mat disp;
        s->compute(gl, gr, disp);
        return toFloatDisparity(disp, 0);
    };
    return m;
}

/** Methods by id ("dt", "sgbm3way", "sgbm", "bm"; "dt_learned" needs weightsFile). Unknown ids
throw; an unsupported dt_learned is skipped with a message on `log`. */
inline std::vector<Method> makeMethods(const std::vector<std::string>& ids,
                                       const std::string& weightsFile, std::ostream& log,
                                       const DTParams& dtParams = {})
{
    std::vector<Method> out;
    for (const auto& id : ids)
    {
        if (id == "dt")
            out.push_back(makeDTMethod("dt", "", dtParams));
        else if (id == "dt_builtin")
            out.push_back(makeDTMethod("dt_builtin", StereoDTMatcher::builtinWeights(), dtParams));
        else if (id == "sgbm3way")
            out.push_back(makeSGBMMethod(StereoSGBM::MODE_SGBM_3WAY));
        else if (id == "sgbm")
            out.push_back(makeSGBMMethod(StereoSGBM::MODE_SGBM));
        else if (id == "bm")
            out.push_back(makeBMMethod());
        else if (id == "dt_learned")
        {
            std::string why;
            Method m = makeDTLearnedMethod(weightsFile, why, dtParams);
            if (m.run)
                out.push_back(m);
            else
                log << "--weights=" << weightsFile << ": cannot load, dt_learned skipped: " << why
                    << "\n";
        }
        else
            CV_Error(Error::StsBadArg, "unknown method: " + id);
    }
    return out;
}

struct RegionResult
{
    std::string
        region;      //!< "all" (every pixel with GT), "noc" (non-occluded) or an ErrorRegion's name
    ErrorStats raw;  //!< INVALID_AS_ERROR
    ErrorStats filled;  //!< INVALID_FILLED
    int scenes = 1;     //!< scenes averaged (> 1 only in per-dataset means)
};

struct SceneResult
{
    std::string dataset, scene, method;
    int width = 0, height = 0, ndisp = 0;  //!< ndisp: the scene's range (before rounding)
    int scenes = 1;                        //!< scenes averaged (per-dataset means)
    double timeMs = 0;                     //!< wall time of run() (first call includes setup)
    std::string occlusionSource;           //!< where "occluded" comes from (sceneOcclusion)
    std::vector<RegionResult> regions;     //!< "all", "noc" (where the data has it)
    std::vector<RegionResult> breakdown;   //!< "all" and the errorRegions (breakdownTable)
    Mat disparity;                         //!< kept when EvalOptions::keepDisparities
};

struct EvalOptions
{
    int ndispOverride = 0;                 //!< > 0: every scene gets this range
    std::vector<std::string> sceneFilter;  //!< non-empty: only these scene names
    std::string outDir;                    //!< non-empty: write colourized disparity + error images
    bool keepDisparities = false;
    int cropMargin = 0;  //!< > 0: each method also runs on the pair cropped by this on every side
    std::ostream* log = nullptr;  //!< progress messages
};

struct EvalResult
{
    std::vector<SceneResult> scenes;  //!< one per (scene, method), in run order
    std::vector<SceneResult> means;   //!< one per (dataset, method): mean of per-scene numbers
};

/** Adds `scene`'s regions to the running sums `sum` (matched by name; a region without a pixel,
such as tsukuba's border frame that has no GT, is left out). */
inline void accumulateRegions(std::vector<RegionResult>& sum,
                              const std::vector<RegionResult>& scene)
{
    auto add = [](ErrorStats& a, const ErrorStats& b) {
        a.count += b.count;
        a.validPred += b.validPred;
        a.bad1 += b.bad1;
        a.bad2 += b.bad2;
        a.bad3 += b.bad3;
        a.d1 += b.d1;
        a.epe += b.epe;
        a.density += b.density;
    };
    for (const auto& r : scene)
    {
        if (r.raw.count == 0) continue;
        auto it = std::find_if(sum.begin(), sum.end(),
                               [&](const RegionResult& x) { return x.region == r.region; });
        if (it == sum.end())
        {
            sum.push_back(RegionResult{ r.region, {}, {}, 0 });
            it = sum.end() - 1;
        }
        add(it->raw, r.raw);
        add(it->filled, r.filled);
        ++it->scenes;
    }
}

/** Divides the sums of accumulateRegions() by each region's scene count. */
inline void averageRegions(std::vector<RegionResult>& sum)
{
    for (auto& r : sum)
    {
        const double k = 1.0 / r.scenes;
        for (ErrorStats* e : { &r.raw, &r.filled })
        {
            e->bad1 *= k;
            e->bad2 *= k;
            e->bad3 *= k;
            e->d1 *= k;
            e->epe *= k;
            e->density *= k;
        }
    }
}

/** Mean of the per-scene percentages / EPE (each scene weighs the same, like the Middlebury
tables); count and validPred are summed. Regions missing in a scene, or without a pixel there,
are averaged over the scenes that have them. */
inline std::vector<SceneResult> datasetMeans(const std::vector<SceneResult>& scenes)
{
    std::vector<SceneResult> out;
    std::map<std::pair<std::string, std::string>, size_t> at;
    for (const auto& s : scenes)
    {
        auto key = std::make_pair(s.dataset, s.method);
        if (!at.count(key))
        {
            at[key] = out.size();
            SceneResult m;
            m.dataset = s.dataset;
            m.scene = "mean";
            m.method = s.method;
            m.scenes = 0;
            out.push_back(m);
        }
        SceneResult& m = out[at[key]];
        m.occlusionSource =
            m.scenes == 0 || m.occlusionSource == s.occlusionSource ? s.occlusionSource : "mixed";
        ++m.scenes;
        m.timeMs += s.timeMs;
        accumulateRegions(m.regions, s.regions);
        accumulateRegions(m.breakdown, s.breakdown);
    }
    for (SceneResult& m : out)
    {
        m.timeMs /= m.scenes;
        averageRegions(m.regions);
        averageRegions(m.breakdown);
    }
    return out;
}

/** Scores `pred` on each named region (empty mask = every pixel with GT), both policies. */
inline std::vector<RegionResult> regionStats(const Mat& pred, const Mat& gt,
                                             const std::vector<ErrorRegion>& regions)
{
    std::vector<RegionResult> out;
    for (const ErrorRegion& r : regions)
        out.push_back({ r.name, computeErrorStats(pred, gt, r.mask, INVALID_AS_ERROR),
                        computeErrorStats(pred, gt, r.mask, INVALID_FILLED) });
    return out;
}

/** Evaluates one prediction on a loaded scene: region "all", plus "noc" when the scene has a
non-occlusion mask / noc GT. */
inline std::vector<RegionResult> evaluatePrediction(const Mat& pred, const SceneData& d)
{
    std::vector<ErrorRegion> regions = { { "all", Mat() } };
    if (!d.noc.empty()) regions.push_back({ "noc", d.noc });
    return regionStats(pred, d.gt, regions);
}

/** The width of the cropped table's frame, as the breakdown's border. */
constexpr int kCropFrame = 8;

/** The cropped table's region of a side (BorderSide; -1: the whole frame), before its " (full)"
or " (crop)". */
inline const char* croppedRegion(int side)
{
    static const char* names[] = { "crop frame", "crop top", "crop bottom", "crop left",
                                   "crop right" };
    return names[side + 1];
}

/** The regions of the cropped table: the frame (kCropFrame px) of `d`'s pair cropped by
`margin` px on every side, and its four sides, each scored on the full image's prediction `pred`
(where those pixels are interior) as "<region> (full)" and on `m` run on the crop as
"<region> (crop)" (croppedFrameMask); empty when the crop would have no interior. */
inline std::vector<RegionResult> croppedFrameRegions(const Method& m, const SceneData& d,
                                                     const Mat& pred, int ndisp, int margin)
{
    const Rect crop(margin, margin, d.gt.cols - 2 * margin, d.gt.rows - 2 * margin);
    if (crop.width <= 2 * kCropFrame || crop.height <= 2 * kCropFrame) return {};
    const Mat gtCrop = d.gt(crop).clone();
    const Mat predCrop = m.run(d.left(crop).clone(), d.right(crop).clone(), ndisp);
    const Mat predFull = pred(crop).clone();
    std::vector<ErrorRegion> full, cropped;
    for (int side = -1; side <= BORDER_RIGHT; ++side)
    {
        const Mat mask = croppedFrameMask(gtCrop, kCropFrame, side);
        full.push_back({ std::string(croppedRegion(side)) + " (full)", mask });
        cropped.push_back({ std::string(croppedRegion(side)) + " (crop)", mask });
    }
    std::vector<RegionResult> out = regionStats(predFull, gtCrop, full);
    for (RegionResult& r : regionStats(predCrop, gtCrop, cropped)) out.push_back(std::move(r));
    return out;
}

inline EvalResult evaluateDataset(const std::vector<SceneInfo>& scenes,
                                  const std::vector<Method>& methods, const EvalOptions& opt)
{
    namespace fs = std::filesystem;
    EvalResult res;
    if (!opt.outDir.empty()) fs::create_directories(opt.outDir);
    for (const auto& info : scenes)
    {
        if (!opt.sceneFilter.empty() && std::find(opt.sceneFilter.begin(), opt.sceneFilter.end(),
                                                  info.scene) == opt.sceneFilter.end())
            continue;
        const SceneData d = loadScene(info);
        std::string occSource;
        std::vector<ErrorRegion> breakdown =
            errorRegions(d.gt, sceneOcclusion(d, occSource), d.left);
        breakdown.insert(breakdown.begin(), ErrorRegion{ "all", Mat() });
        const int ndisp =
            opt.ndispOverride > 0 ? opt.ndispOverride : (info.ndisp > 0 ? info.ndisp : 64);
        float gtMax = 0;
        for (int y = 0; y < d.gt.rows; ++y)
            for (int x = 0; x < d.gt.cols; ++x)
                if (hasGT(d.gt.at<float>(y, x))) gtMax = std::max(gtMax, d.gt.at<float>(y, x));
        for (const auto& m : methods)
        {
            if (opt.log)
                *opt.log << info.dataset << "/" << info.scene << " " << m.id << " (ndisp " << ndisp
                         << ")... " << std::flush;
            const auto t0 = std::chrono::steady_clock::now();
            const Mat pred = m.run(d.left, d.right, ndisp);
            const auto t1 = std::chrono::steady_clock::now();
            SceneResult r;
            r.dataset = info.dataset;
            r.scene = info.scene;
            r.method = m.id;
            r.width = d.left.cols;
            r.height = d.left.rows;
            r.ndisp = ndisp;
            r.timeMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
            r.regions = evaluatePrediction(pred, d);
            r.breakdown = regionStats(pred, d.gt, breakdown);
            r.occlusionSource = occSource;
            if (opt.cropMargin > 0)
                for (RegionResult& c : croppedFrameRegions(m, d, pred, ndisp, opt.cropMargin))
                    r.breakdown.push_back(std::move(c));
            if (opt.keepDisparities) r.disparity = pred;
            if (opt.log) *opt.log << r.timeMs << " ms\n";
            if (!opt.outDir.empty())
            {
                const std::string base =
                    (fs::path(opt.outDir) / (info.dataset + "_" + info.scene + "_" + m.id))
                        .string();
                imwrite(base + "_disp.png", colorizeDisparity(pred, gtMax * 1.1f));
                imwrite(base + "_err.png", kittiErrorImage(pred, d.gt, d.noc));
            }
            res.scenes.push_back(std::move(r));
        }
    }
    res.means = datasetMeans(res.scenes);
    return res;
}

inline std::string fmt2(double v)
{
    return cv::format("%.2f", v);
}

/** One markdown row: | dataset | scene | method | region | density | bad-1 | bad-2 | bad-3 | D1 | EPE | */
inline std::string markdownRow(const SceneResult& s, const RegionResult& r, InvalidPolicy p)
{
    const ErrorStats& e = p == INVALID_FILLED ? r.filled : r.raw;
    return "| " + s.dataset + " | " +
           (s.scene == "mean" ? "mean of " + std::to_string(r.scenes) : s.scene) + " | " +
           s.method + " | " + r.region + " | " + fmt2(e.density) + " | " + fmt2(e.bad1) + " | " +
           fmt2(e.bad2) + " | " + fmt2(e.bad3) + " | " + fmt2(e.d1) + " | " + fmt2(e.epe) + " |";
}

/** The breakdown region `region` of `s`, or null when the scene lacks it (no pixel). */
inline const RegionResult* breakdownRegion(const SceneResult& s, const std::string& region)
{
    for (const auto& x : s.breakdown)
        if (x.region == region && x.raw.count > 0) return &x;
    return nullptr;
}

/** The bad-2 rate of `region` in `s` and, in per-scene rows, its share of the scene's bad-2
pixels: "rate (share)"; "-" when the scene lacks the region. */
inline std::string breakdownCell(const SceneResult& s, const std::string& region)
{
    const RegionResult* r = breakdownRegion(s, region);
    if (!r) return "-";
    const RegionResult* all = breakdownRegion(s, "all");
    const double errors = r->raw.bad2 * double(r->raw.count),
                 total = all ? all->raw.bad2 * double(all->raw.count) : 0.0;
    if (s.scene == "mean" || total <= 0) return fmt2(r->raw.bad2);
    return fmt2(r->raw.bad2) + " (" + cv::format("%.0f", 100.0 * errors / total) + ")";
}

/** A breakdown table row's first cells: "| dataset | scene (or mean of N) | method". */
inline std::string breakdownRowStart(const SceneResult& s)
{
    return "| " + s.dataset + " | " +
           (s.scene == "mean" ? "mean of " + std::to_string(s.scenes) : s.scene) + " | " + s.method;
}

/** The border frame's error rate over the interior's (invalid pixels counted as errors), of
bad-2 or of D1: "-" without a border or an interior error. */
inline std::string borderRatioCell(const SceneResult& s, bool d1)
{
    const RegionResult* b = breakdownRegion(s, "border");
    const RegionResult* i = breakdownRegion(s, "interior");
    if (!b || !i) return "-";
    const double rb = d1 ? b->raw.d1 : b->raw.bad2, ri = d1 ? i->raw.d1 : i->raw.bad2;
    return ri > 0 ? cv::format("%.2f", rb / ri) : "-";
}

/** The border frame by the edge it is near: the interior's and the frame's bad-2, their ratios
(bad-2 and D1; issue 20 asks for at most 1.5) and each side's bad-2 with its share of the scene's
bad-2 pixels. */
inline std::string borderSideTable(const EvalResult& res)
{
    std::ostringstream o;
    o << "\n### The border frame by side\n\n"
         "| dataset | scene | method | interior | border 8 px | border / interior bad-2 | "
         "border / interior D1 | top | bottom | left | right |\n"
         "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto* rows : { &res.scenes, &res.means })
        for (const auto& s : *rows)
        {
            o << breakdownRowStart(s) << " | " << breakdownCell(s, "interior") << " | "
              << breakdownCell(s, "border") << " | " << borderRatioCell(s, false) << " | "
              << borderRatioCell(s, true);
            for (BorderSide side : { BORDER_TOP, BORDER_BOTTOM, BORDER_LEFT, BORDER_RIGHT })
                o << " | " << breakdownCell(s, borderSideRegion(side));
            o << " |\n";
        }
    o << "\nbad-2 % (in brackets, per scene: the share of the scene's bad-2 pixels, %) of the "
         "matchable pixels within 8 px of each edge (a corner counts for two sides); the ratios "
         "divide the frame's bad-2 or D1 rate by the interior's.\n";
    return o.str();
}

/** "Where the errors are": per scene and dataset mean, the bad-2 rate of each breakdown region
(errorRegions; invalid pixels counted as errors), then the border frame by side. */
inline std::string breakdownTable(const EvalResult& res)
{
    const char* regions[] = {
        "all", "interior", "border", "unmatchable", "occluded", "textureless"
    };
    std::ostringstream o;
    o << "## Where the errors are\n\n"
         "bad-2 % of each region; in brackets, per scene: the region's share of the scene's bad-2 "
         "pixels (%).\n\n"
         "| dataset | scene | method | all | interior | border 8 px | x < d | occluded | "
         "textureless | occlusion from |\n"
         "|---|---|---|---:|---:|---:|---:|---:|---:|---|\n";
    for (const auto* rows : { &res.scenes, &res.means })
        for (const auto& s : *rows)
        {
            o << breakdownRowStart(s);
            for (const char* r : regions) o << " | " << breakdownCell(s, r);
            o << " | " << (s.occlusionSource.empty() ? "-" : s.occlusionSource) << " |\n";
        }
    o << "\nRegions (pixels with GT of the left view): `interior` and `border 8 px` (within 8 px "
         "of an "
         "image edge) split the pixels whose true match x - d lies inside the right image; `x < d` "
         "are the others, which no matcher can match; `occluded` (matchable pixels hidden from the "
         "right camera) comes from the data's occlusion mask (`mask`), else from the two views' GT "
         "(`lr-gt`: the right GT at x - d differs by more than 1 px), else from a non-occlusion "
         "mask "
         "(`noc-mask`); `textureless`: matchable pixels where the 3x3 mean of the squared "
         "horizontal "
         "gradient ((I(x+1) - I(x-1)) / 2)^2 of the gray left image is below 4 (Scharstein & "
         "Szeliski 2002). occluded and textureless overlap interior and border.\n";
    o << borderSideTable(res);
    return o.str();
}

/** A cropped-table cell: the bad-2 of `region`'s pixels in the full image's prediction and in
the crop's, "full -> crop"; "-" when the scene lacks the region. */
inline std::string croppedCell(const SceneResult& s, const std::string& region)
{
    const RegionResult* full = breakdownRegion(s, region + " (full)");
    const RegionResult* crop = breakdownRegion(s, region + " (crop)");
    if (!full || !crop) return "-";
    return fmt2(full->raw.bad2) + " → " + fmt2(crop->raw.bad2);
}

/** What the image edges themselves cost (issue 20): the pixels that become the 8 px frame when
the pair is cropped by EvalOptions::cropMargin on every side, scored in the full image (where
they are interior) and in the crop; the same pixels, so the ratio is what the missing neighbours
cost, not what lies at the edge. */
inline std::string croppedTable(const EvalResult& res, int margin)
{
    std::ostringstream o;
    o << "\n### What the edges cost: the same pixels as interior and as frame\n\n"
         "| dataset | scene | method | crop frame | crop / full | top | bottom | left | right |\n"
         "|---|---|---|---:|---:|---:|---:|---:|---:|\n";
    for (const auto* rows : { &res.scenes, &res.means })
        for (const auto& s : *rows)
        {
            const RegionResult* full = breakdownRegion(s, "crop frame (full)");
            const RegionResult* crop = breakdownRegion(s, "crop frame (crop)");
            o << breakdownRowStart(s) << " | " << croppedCell(s, "crop frame") << " | "
              << (full && crop && full->raw.bad2 > 0 ? fmt2(crop->raw.bad2 / full->raw.bad2) : "-");
            for (int side = BORDER_TOP; side <= BORDER_RIGHT; ++side)
                o << " | " << croppedCell(s, croppedRegion(side));
            o << " |\n";
        }
    o << "\nbad-2 % of the pixels within " << kCropFrame << " px of the edges of the pair cropped "
      << "by " << margin << " px on every side (with GT, x - d inside the cropped right image): "
      << "in the full image's result, where they are interior → in the crop's, where they are "
         "the frame; `crop / full` divides the two.\n";
    return o.str();
}

inline std::string markdownTables(const EvalResult& res, const std::vector<Method>& methods)
{
    std::ostringstream o;
    const char* head = "| dataset | scene | method | region | density % | bad-1 % | bad-2 % | "
                       "bad-3 % | D1 % | EPE px |\n"
                       "|---|---|---|---|---:|---:|---:|---:|---:|---:|\n";
    const char* policyName[2] = {
        "invalid pixels counted as errors (bad-t and D1 count them as outliers; EPE over valid "
        "pixels only)",
        "invalid pixels filled first (KITTI background interpolation: smaller of the nearest valid "
        "disparities left/right on the row)"
    };
    for (int part = 0; part < 2; ++part)
    {
        const auto& rows = part == 0 ? res.means : res.scenes;
        o << (part == 0 ? "## Mean per dataset (each scene weighs the same)\n\n"
                        : "## Per scene\n\n");
        for (int p = 0; p < 2; ++p)
        {
            o << "### " << policyName[p] << "\n\n" << head;
            for (const auto& s : rows)
                for (const auto& r : s.regions) o << markdownRow(s, r, InvalidPolicy(p)) << "\n";
            o << "\n";
        }
    }
    o << "Regions: `all` = every pixel with ground truth; `noc` = non-occluded pixels (Middlebury "
         "mask_nonocc / KITTI disp_noc), only where the data has them. bad-t: % of pixels with "
         "|d - gt| > t px; D1: % with |d - gt| > 3 px and > 5 % of gt; density: % of pixels the "
         "method gave a disparity (before filling).\n\nMethods:\n\n";
    for (const auto& m : methods) o << "- `" << m.id << "`: " << m.params << "\n";
    return o.str();
}

/** The regions of a row of the CSV: the main ones, then the breakdown's (its "all" is the same). */
inline std::vector<RegionResult> csvRegions(const SceneResult& s)
{
    std::vector<RegionResult> out = s.regions;
    for (const auto& r : s.breakdown)
        if (r.region != "all") out.push_back(r);
    return out;
}

inline std::string csvTable(const EvalResult& res)
{
    std::ostringstream o;
    o << "dataset,scene,method,region,policy,scenes,width,height,ndisp,count,valid,density,bad1,"
         "bad2,bad3,d1,epe,time_ms\n";
    for (const auto* rows : { &res.scenes, &res.means })
        for (const auto& s : *rows)
            for (const auto& r : csvRegions(s))
                for (int p = 0; p < 2; ++p)
                {
                    const ErrorStats& e = p ? r.filled : r.raw;
                    o << s.dataset << "," << s.scene << "," << s.method << "," << r.region << ","
                      << (p ? "filled" : "invalid_as_error") << "," << r.scenes << "," << s.width
                      << "," << s.height << "," << s.ndisp << "," << e.count << "," << e.validPred
                      << ","
                      << cv::format("%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f", e.density, e.bad1, e.bad2,
                                    e.bad3, e.d1, e.epe, s.timeMs)
                      << "\n";
                }
    return o.str();
}

inline nlohmann::json toJson(const EvalResult& res, const std::vector<Method>& methods)
{
    auto stats = [](const ErrorStats& e) {
        return nlohmann::json{ { "count", e.count },     { "valid", e.validPred },
                               { "density", e.density }, { "bad1", e.bad1 },
                               { "bad2", e.bad2 },       { "bad3", e.bad3 },
                               { "d1", e.d1 },           { "epe", e.epe } };
    };
    auto rows = [&](const std::vector<SceneResult>& v) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& s : v)
        {
            nlohmann::json j{ { "dataset", s.dataset },
                              { "scene", s.scene },
                              { "method", s.method },
                              { "scenes", s.scenes },
                              { "width", s.width },
                              { "height", s.height },
                              { "ndisp", s.ndisp },
                              { "time_ms", s.timeMs },
                              { "occlusion_source", s.occlusionSource } };
            for (const auto& r : s.regions)
                j["regions"][r.region] = { { "scenes", r.scenes },
                                           { "invalid_as_error", stats(r.raw) },
                                           { "filled", stats(r.filled) } };
            for (const auto& r : s.breakdown)
                j["breakdown"][r.region] = { { "scenes", r.scenes },
                                             { "invalid_as_error", stats(r.raw) },
                                             { "filled", stats(r.filled) } };
            a.push_back(j);
        }
        return a;
    };
    nlohmann::json m = nlohmann::json::array();
    for (const auto& x : methods) m.push_back({ { "id", x.id }, { "params", x.params } });
    return { { "methods", m }, { "scenes", rows(res.scenes) }, { "means", rows(res.means) } };
}

}}}  // namespace cv::dt::eval

#endif
