// SPDX-License-Identifier: Apache-2.0
// opencv_dt evaluation: dataset loading (OpenCV imgcodecs + nlohmann_json; dataset.cpp), shared
// by the evaluation tool and the tests.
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

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace cv { namespace dt { namespace eval {

/** One stereo pair with ground truth; images are loaded lazily by loadScene(). */
struct SceneInfo
{
    std::string dataset, scene;
    std::string left, right;  //!< absolute or cwd-relative paths
    std::string gt;           //!< GT disparity of the left view (all pixels with GT)
    std::string gtFormat;     //!< "png", "pgm" or "pfm"
    double gtScale = 1.0;     //!< stored value / gtScale = disparity in px
    std::string gtNoc;        //!< optional GT restricted to non-occluded pixels (KITTI)
    std::string gtRight;      //!< optional GT disparity of the right view (same format and scale)
    std::string nocMask;      //!< optional mask file
    bool nocMaskIsOcclusion =
        false;  //!< mask file marks occluded pixels (255) instead of evaluated
    bool nocMaskStrict255 =
        false;         //!< only value 255 is "non-occluded" (Middlebury 2014: 128 = occ)
    int channels = 3;  //!< 1: read the images as grayscale
    int ndisp = 0;     //!< disparity search range [0, ndisp) that covers the GT
};

/** A loaded scene. gt and gtRight are CV_32F (px; non-finite or 0 = no GT; gtRight empty when the
data has none). noc is empty or CV_8U (!= 0 = non-occluded pixel to evaluate in the "noc"
region). occ is empty or CV_8U (255 = occluded in the left view), only where the data has an
occlusion mask proper (index.json masks.occ_left). */
struct SceneData
{
    Mat left, right, gt, gtRight, noc, occ;
};

enum DatasetLayout
{
    LAYOUT_UNKNOWN = 0,
    LAYOUT_INDEX = 1,
    LAYOUT_KITTI = 2,
    LAYOUT_MB2014 = 3
};

DatasetLayout detectDatasetLayout(const std::string& dir);

/** Scenes of an index.json (`path` = the file or its folder). Throws a cv::Exception naming the
scene when ndisp_suggested is present but not an integer in [1, 4094]. */
std::vector<SceneInfo> listIndexScenes(const std::string& path);

/** KITTI 2015 / 2012 training folder. ndisp: the search range given to every scene. */
std::vector<SceneInfo> listKittiScenes(const std::string& dir, int ndisp);

/** The ndisp= line of a Middlebury calib.txt, 0 when there is none (the default applies);
throws when it is not a positive integer (at most 4094). */
int calibNdisp(const std::string& path);

/** Middlebury 2014 folder (scene folders with im0.png, im1.png, disp0GT.pfm, calib.txt). */
std::vector<SceneInfo> listMiddlebury2014Scenes(const std::string& dir);

/** Lists the scenes of any supported layout; throws on an unknown one.
@param kittiNdisp search range for KITTI scenes (KITTI has no per-scene value). */
std::vector<SceneInfo> listScenes(const std::string& path, int kittiNdisp = 192);

/** Reads a scene's images, GT, its non-occlusion mask and its right-view GT (when listed). */
SceneData loadScene(const SceneInfo& s);

}}}  // namespace cv::dt::eval

#endif
