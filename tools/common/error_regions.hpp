// SPDX-License-Identifier: Apache-2.0
// Where the errors are: the regions of the left view that stereo_dt_eval scores separately
// (issue 20). Every mask is CV_8UC1, 255 = in the region, of the ground truth's size.
#ifndef OPENCV_DT_TOOLS_ERROR_REGIONS_HPP
#define OPENCV_DT_TOOLS_ERROR_REGIONS_HPP

#include "dataset.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace cv { namespace dt { namespace eval {

/** The pixels within `width` px of any image edge. */
Mat borderFrameMask(Size size, int width);

/** The image edges, for borderSideMask. */
enum BorderSide
{
    BORDER_TOP = 0,
    BORDER_BOTTOM = 1,
    BORDER_LEFT = 2,
    BORDER_RIGHT = 3
};

/** The pixels within `width` px of one image edge (the rows or columns of that side of
borderFrameMask; a corner belongs to its two sides). */
Mat borderSideMask(Size size, int width, BorderSide side);

/** The name of a side's breakdown region: "border top", "border bottom", "border left", "border
right". */
const char* borderSideRegion(BorderSide side);

/** The frame of a crop, for stereo_dt_eval's cropped table: the pixels of `gtCrop` (the GT of
the pair cropped on every side, in the crop's coordinates) within `frame` px of the crop's edges
whose true match x - gt lies inside the cropped right image, or of one `side` of them (`side` < 0:
the whole frame). In the full image these pixels are interior when the crop is wider than the
frame, so their errors in the two runs separate what the missing neighbours cost from what lies
there. */
Mat croppedFrameMask(const Mat& gtCrop, int frame, int side = -1);

/** The left-view pixels whose true match x - gt lies left of the right image (x < gt): no
matcher can find them, only the fill can extrapolate them. Pixels without GT are 0. */
Mat unmatchableMask(const Mat& gt);

/** Occluded left-view pixels from the two views' ground truths: the right GT at the true match
x - gt (rounded) is known and differs from gt by more than `tolerance` px, so a nearer surface
hides the point from the right camera. Unmatchable pixels (x < gt) and pixels without either
GT are 0. */
Mat occlusionFromRightGT(const Mat& gt, const Mat& gtRight, float tolerance = 1.f);

/** Textureless pixels as in Scharstein & Szeliski's Middlebury taxonomy (IJCV 2002): the mean
over a window x window box of the squared horizontal gradient ((I(x+1) - I(x-1)) / 2)^2 of the
gray image (BGR converted, 8-bit levels) is below `threshold`. */
Mat texturelessMask(const Mat& image, int window = 3, double threshold = 4.0);

/** The occluded pixels of a loaded scene (CV_8UC1, 255 = occluded) and, in `source`, where they
come from, in this order: "mask" (the data's occlusion mask, SceneData::occ), "lr-gt"
(occlusionFromRightGT with the right-view GT), "noc-mask" (pixels with GT outside the
non-occlusion mask; Middlebury's also leave out the x < gt columns and, on venus, a 10 px frame,
which is why it comes last), else empty with source "none". */
Mat sceneOcclusion(const SceneData& d, std::string& source);

/** A named region of the error breakdown. */
struct ErrorRegion
{
    std::string name;  //!< interior, border, unmatchable, occluded, textureless
    Mat mask;          //!< CV_8UC1, 255 = evaluated
};

/** The breakdown of a scene's pixels with GT: "interior" and "border" (within `frame` px of an
edge) partition the matchable pixels, "unmatchable" holds the rest (x < gt); "occluded" (only when
`occluded` is not empty) and "textureless" (see texturelessMask) cut across them, matchable
pixels only; the four borderSideRegion() regions split "border" by the edge it is near (corners
in two of them). */
std::vector<ErrorRegion> errorRegions(const Mat& gt, const Mat& occluded, const Mat& leftImage,
                                      int frame = 8);

}}}  // namespace cv::dt::eval

#endif
