// SPDX-License-Identifier: Apache-2.0
// opencv_dt: dense stereo matching by domain-transform cost aggregation (Kuzmin, Mikushin,
// Lempitsky 2017, "End-to-end learning of cost-volume aggregation for real-time dense stereo"),
// every stage an OpenCL kernel, with a plain C++ reference path.
#ifndef OPENCV_DT_STEREO_DT_MATCHER_HPP
#define OPENCV_DT_STEREO_DT_MATCHER_HPP

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "opencv_dt/export.hpp"

namespace cv { namespace dt {

/** @brief Dense stereo matcher: census+SAD cost volume, domain-transform aggregation, WTA,
left-right check, MC-CNN style filling and a colour-weighted median of the filled pixels.

Usage:
@code
    cv::Ptr<cv::dt::StereoDTMatcher> m = cv::dt::StereoDTMatcher::create(128);
    m->compute(left, right, disparity);   // Mat or UMat, 8UC1 or 8UC3 (BGR), same size and type
@endcode

Inputs: rectified left and right images, CV_8UC1 or CV_8UC3 (BGR), equal size and type; ROI views
are accepted. The left image is the reference.

Output (like StereoBM/StereoSGBM):
- by default CV_16S holding disparity * 16 (DISP_SCALE, 4 fractional bits);
- CV_32F disparity in pixels when the caller passes an output of fixed type CV_32F
  (e.g. `Mat disp(size, CV_32F); m->compute(l, r, disp);` with `_OutputArray::fixedType()`, or a
  UMat/Mat already of that type created through `cv::Mat_<float>`);
- pixels without a disparity get `(minDisparity - 1) * 16` (CV_16S) or `minDisparity - 1`
  (CV_32F). With the left-right check and filling on (disp12MaxDiff >= 0) every pixel gets a
  disparity: the fill also extrapolates the columns x < minDisparity, which match nothing.

Parameters inherited from cv::StereoMatcher keep their OpenCV meaning:
- minDisparity (may be negative) and numDisparities (any value >= 1): the search range is
  [minDisparity, minDisparity + numDisparities - 1]; every |d| must be smaller than the width.
- blockSize: the census window (odd, 3..7; default 7; 7x7 = 48 bits).
- disp12MaxDiff: left-right check tolerance in pixels; < 0 disables the check and the fill.
- speckleWindowSize / speckleRange: OpenCV's cv::filterSpeckles on the 16x output (0 = off);
  speckleRange at most 134,217,727 (the filter compares 16 * speckleRange, an int).
  It runs on the host, so enabling it costs one download and upload of the disparity map.

Device: when OpenCV's OpenCL is active (cv::ocl::useOpenCL()), the matcher runs in OpenCV's
context and queue, so UMat inputs and outputs stay on the device. When OpenCV has no OpenCL
device (for instance only a CPU device such as PoCL, which OpenCV ignores unless
OPENCV_OPENCL_DEVICE=:CPU: is set), the matcher selects a device itself, a GPU first, else a CPU
device, without changing OpenCV's state. When the caller disabled OpenCL
(cv::ocl::setUseOpenCL(false)) while OpenCV has a device, or when there is no OpenCL device, the
C++ reference path computes the same result (the device stores the aggregated costs in half
precision by default, so a few disparities differ by rounding). setExecutionMode() overrides
this choice; getDeviceInfo() says what ran.

Limits (compute() throws a cv::Exception giving the value and the limit, before allocating):
- image size: each dimension at most 65,535 pixels (the fill's distances are 16-bit), and at
  most 536,870,911 pixels in all (INT_MAX / 4: the kernels address a CV_32F map with 32-bit
  byte offsets);
- disparity range: numDisparities in 1..4094 and smaller than the width, minDisparity in
  [-2047, 2047], the range [minDisparity, minDisparity + numDisparities - 1] within
  (-width, width) and within [-2047, 2047] (the CV_16S output holds disparity * 16);
- cost volume: width x height x numDisparities cells of 4 bytes, counted in 64 bits (within
  the limits above one row of it, width x numDisparities cells plus padding, fits an int);
- memory: the volume dominates (a few full-size maps come on top). On OpenCL it must fit the
  device's largest allocation (CL_DEVICE_MAX_MEM_ALLOC_SIZE) and 90 % of its global memory; on
  the C++ reference path the machine's physical memory. getDeviceMemoryUsage() says what is held.

Output range: every value is a disparity of the range or the invalid value above, whatever the
weights do (setWeights() refuses weights that could drive the network beyond float range).

Thread safety: one matcher may be shared by several threads. compute() and every other method
take the matcher's mutex, so calls on one instance run one at a time and each compute() sees
one set of parameters (a setter called while another thread computes waits for it). For
parallel work give each thread its own matcher: separate matchers share only the compiled
OpenCL programs and the parsed built-in model, which are thread-safe.

Video: a matcher reused for frames of one size and unchanged parameters allocates no buffer and
builds no OpenCL program after the first frame (getDeviceMemoryUsage() stays constant), with the
classical edge weights (learned weights: the CNN takes its layers' outputs from OpenCV's buffer
pool each frame, so that no queued kernel still reads a reused one). With
UMat inputs and a UMat output in OpenCV's context, compute() only enqueues the frame's kernels
on OpenCV's queue and returns without waiting for the device (no cv::ocl::finish(), no blocking
read), so the caller can prepare frame n+1 while frame n runs; reading the output (getMat(),
copyTo() to a Mat) waits for it. Each frame then needs its own output UMat if earlier outputs
are still to be read, and the inputs must stay unchanged until the output is read. Mat inputs
are uploaded and a Mat output downloaded, which waits; profiling and the speckle filter (a host
step with its own temporary buffers) wait too.
*/
class CV_EXPORTS_W OPENCV_DT_EXPORTS StereoDTMatcher : public StereoMatcher
{
public:
    /** @brief Where compute() runs. */
    enum ExecutionMode
    {
        EXEC_AUTO = 0,       //!< OpenCL as described above, else the C++ reference path
        EXEC_REFERENCE = 1,  //!< always the C++ reference path
        EXEC_OPENCL = 2      //!< OpenCL required: compute() throws when no device is found
    };

    /** @brief Creates the matcher, with the classical edge weights. Every argument has a default.
    A learned model is one call away: setWeights(builtinWeights()) for the model embedded in the
    library, or setWeights(file).
    @param numDisparities size of the disparity search range (>= 1)
    @param minDisparity smallest disparity searched (may be negative)
    @param blockSize census window size (odd, 3..7)
    @return the new matcher
    */
    CV_WRAP static Ptr<StereoDTMatcher> create(int numDisparities = 128, int minDisparity = 0,
                                               int blockSize = 7);

    /** @brief Creates the matcher with the edge weights of `weightsFile` (as setWeights()); the
    census window and alpha are the file's.
    @param numDisparities size of the disparity search range (>= 1)
    @param weightsFile a weights file (safetensors, the format of opencv_dt's trainer),
    builtinWeights(), or an empty string for the classical weights
    @return the new matcher
    */
    CV_WRAP static Ptr<StereoDTMatcher> create(int numDisparities, const String& weightsFile);

    /** @brief The name of the built-in model, accepted by setWeights() and create(), recorded by
    write(). Where the built-in model cannot run (images smaller than its network needs),
    compute() uses the classical weights instead of throwing.
    @return "builtin:<file name>"
    */
    CV_WRAP static String builtinWeights();

    /** @brief Learned edge weights: the HED-style CNN of the weights file predicts W_hor and
    W_vert instead of the classical formula. The file's matcher parameters (alpha, census window)
    become this matcher's values. An empty path selects the classical weights (the default),
    builtinWeights() the built-in model. Throws cv::Exception naming the file (and tensor) when
    it is missing, a directory or malformed (a strict JSON header, finite values, and no values
    that would overflow float in the network); a failed call leaves the matcher exactly as it was.
    @param weightsFile a safetensors file, builtinWeights(), or "" for the classical weights
    */
    CV_WRAP virtual void setWeights(const String& weightsFile) = 0;
    /** @brief Learned edge weights from memory (e.g. a file shipped inside an application), as
    setWeights(const String&).
    @param weightsFileBytes the bytes of a weights file
    */
    virtual void setWeights(const std::vector<uchar>& weightsFileBytes) = 0;
    /** @brief What computes the edge weights.
    @return "classical (sigmaSpatial s, sigmaColor c)" or the model's architecture, size,
    parameter count, sigma (W = exp(-sigma E)) and source
    */
    CV_WRAP virtual String getWeightsInfo() const = 0;

    /** @brief Weight of the SAD term in `alpha*SAD + (1-alpha)*census`.
    @return alpha, in [0, 1]; default 0.43
    */
    CV_WRAP virtual double getAlpha() const = 0;
    /** @brief Sets the weight of the SAD term in `alpha*SAD + (1-alpha)*census`.
    @param alpha in [0, 1]
    */
    CV_WRAP virtual void setAlpha(double alpha) = 0;

    /** @brief sigmaSpatial of the classical edge weights W = exp(-sqrt(2)/sigmaSpatial *
    (1 + sigmaSpatial/sigmaColor * sum_c |dI_c|)), with dI_c the difference of neighbouring
    pixels in 0..255 units.
    @return sigmaSpatial in pixels; default 60
    */
    CV_WRAP virtual double getSigmaSpatial() const = 0;
    /** @brief Sets sigmaSpatial of the classical edge weights (getSigmaSpatial()).
    @param sigmaSpatial pixels, in [1e-6, 1e6], where the weights' float coefficients
    sqrt(2)/sigma stay finite
    */
    CV_WRAP virtual void setSigmaSpatial(double sigmaSpatial) = 0;
    /** @brief sigmaColor of the classical edge weights (getSigmaSpatial()).
    @return sigmaColor in intensity units; default 60
    */
    CV_WRAP virtual double getSigmaColor() const = 0;
    /** @brief Sets sigmaColor of the classical edge weights (getSigmaSpatial()).
    @param sigmaColor intensity units, in [1e-6, 1e6]
    */
    CV_WRAP virtual void setSigmaColor(double sigmaColor) = 0;

    /** @brief How many times the four domain-transform passes are applied.
    @return 1..16; default 1
    */
    CV_WRAP virtual int getDTIterations() const = 0;
    /** @brief Sets how many times the four domain-transform passes are applied.
    @param iterations 1..16
    */
    CV_WRAP virtual void setDTIterations(int iterations) = 0;

    /** @brief The median filter applied last (over valid disparities).
    @return 0 or 1 (off), 3 or 5; default 5
    */
    CV_WRAP virtual int getMedianSize() const = 0;
    /** @brief Sets the median filter applied last (over valid disparities).
    @param size 0 or 1 (off), 3 or 5
    */
    CV_WRAP virtual void setMedianSize(int size) = 0;

    /** @brief Whether the winner-takes-all disparity gets parabolic subpixel refinement.
    @return the setting; default true
    */
    CV_WRAP virtual bool getSubpixel() const = 0;
    /** @brief Turns the parabolic subpixel refinement of the winner-takes-all disparity on or off.
    @param subpixel whether to refine
    */
    CV_WRAP virtual void setSubpixel(bool subpixel) = 0;

    /** @brief Whether the disparities the fill guessed (pixels that fail the left-right check)
    are smoothed by a colour-weighted median of their neighbourhood.
    @return the setting; default true
    */
    CV_WRAP virtual bool getFillSmoothing() const = 0;
    /** @brief Turns the colour-weighted median of the filled pixels on or off. On, each filled
    pixel takes the disparity of the nearby surface of its colour (fewer errors at occlusions and
    on textureless surfaces, docs/pipeline.md stage 5); off saves its time (the `wmf` column of
    docs/results.md, "Speed"). Needs the left-right check (disp12MaxDiff >= 0); without it there is
    no fill to smooth.
    @param smoothing whether to smooth the filled pixels
    */
    CV_WRAP virtual void setFillSmoothing(bool smoothing) = 0;

    /** @brief The peak ratio below which a pixel that passed the left-right check is smoothed by
    the fill's colour-weighted median too.
    @return the threshold; default 0 (off)
    */
    CV_WRAP virtual double getFillSmoothingConfidence() const = 0;
    /** @brief Sends the low-confidence pixels to the fill's colour-weighted median as well: a
    pixel whose left-view peak ratio (the confidence map's measure, 1 - C1/C2) is below
    `minConfidence` takes the weighted median of its neighbourhood even though it passed the
    left-right check. Fewer errors on indoor scenes (0.1: Middlebury 2001 -4 to -41 %, teddy
    -3 %), about the same on driving scenes, and the median's time grows with the share of such
    pixels (a fifth of a KITTI frame at 0.1; docs/pipeline.md stage 5, docs/results.md). Needs
    fill smoothing and the left-right check.
    @param minConfidence the peak ratio in [0, 1]; 0 turns it off
    */
    CV_WRAP virtual void setFillSmoothingConfidence(double minConfidence) = 0;

    /** @brief Where compute() runs.
    @return one of ExecutionMode; default EXEC_AUTO
    */
    CV_WRAP virtual int getExecutionMode() const = 0;
    /** @brief Chooses where compute() runs.
    @param mode one of ExecutionMode
    */
    CV_WRAP virtual void setExecutionMode(int mode) = 0;

    /** @brief What the last compute() ran on; before the first compute(), what it would use.
    @return e.g. "OpenCL (OpenCV context): <device>", "OpenCL (own context): <device>" or
    "C++ reference (<reason>)"
    */
    CV_WRAP virtual String getDeviceInfo() const = 0;

    /** @brief Turns profiling on or off (off by default). When on, compute() waits for each
    stage to finish and records its time, which costs some speed (getStageTimes()).
    @param profiling whether to record the stages' times
    */
    CV_WRAP virtual void setProfiling(bool profiling) = 0;
    /** @brief Whether compute() records the stages' times.
    @return the value of setProfiling(), false by default
    */
    CV_WRAP virtual bool getProfiling() const = 0;
    /** @brief With profiling on: the wall time of each stage of the last compute().
    @return (stage, milliseconds) in the order they ran, as "left view: cost volume" etc.
    */
    virtual std::vector<std::pair<String, double>> getStageTimes() const = 0;
    /** @brief With profiling on and OpenCL in use: the device time of each stage of the last
    compute(), the sum of its kernels' OpenCL profiling events (end - start). The kernels then
    run one at a time, so profiling costs more speed on the device. Copies and OpenCV's own
    kernels (flips, conversions) are not counted.
    @return (stage, milliseconds) with the names and order of getStageTimes(); empty after a
    compute() on the C++ reference path or without profiling
    */
    virtual std::vector<std::pair<String, double>> getStageDeviceTimes() const = 0;

    /** @brief Device memory the matcher holds now: the buffers kept for the last size (cost
    volume, weights, disparities, images, ...) and, with learned weights, the CNN's weights on
    that device. Grows with width x height x numDisparities (the volume).
    @return bytes; 0 before the first compute() on OpenCL (the C++ reference path holds host
    memory only and adds nothing)
    */
    CV_WRAP virtual size_t getDeviceMemoryUsage() const = 0;

    /** @brief Turns the confidence map on or off (off by default: it costs a second pass over
    each pixel's aggregated costs in the winner-takes-all and one more kernel per frame; the
    disparities do not change). Saved by write() as "confidenceEnabled".
    @param enabled whether compute() computes the map read by getConfidenceMap()
    */
    CV_WRAP virtual void setConfidenceEnabled(bool enabled) = 0;
    /** @brief Whether compute() computes the confidence map.
    @return the value of setConfidenceEnabled(), false by default
    */
    CV_WRAP virtual bool getConfidenceEnabled() const = 0;

    /** @brief The confidence of the last compute()'s disparities, computed on its device.

    For pixel p with winner-takes-all disparity k (before subpixel refinement, over the left
    view's aggregated costs C(p, k), the disparities whose match lies in the image):
    `conf(p) = 1 - C(p, k) / C2(p)`, where C2(p) is the smallest cost among the disparities at
    least two away from k (the runner-up: k's neighbours belong to its own minimum); 0 when no
    such disparity exists or C2(p) = 0. conf(p) is then set to 0 where the output has no
    disparity and, with the left-right check on (disp12MaxDiff >= 0), where the pixel failed it
    (its disparity was filled in from neighbours, not matched). Values lie in [0, 1]; higher
    means more reliable.
    The C++ reference path computes the same formula; on the device the costs are stored in half
    precision by default, so both maps agree only where the costs round alike.
    @param confidence output, CV_32F of the input size (a UMat stays on the device)
    @throws cv::Exception if the last compute() did not compute it: none has completed yet, or it
    ran with the confidence off (setConfidenceEnabled); the current setting does not matter
    */
    CV_WRAP virtual void getConfidenceMap(OutputArray confidence) const = 0;

    /** @brief The right view's disparity of the last compute(), as OpenCV's right matchers give
    it (ximgproc::createRightMatcher): for ximgproc::DisparityWLSFilter::filter(left, leftImage,
    out, right) with a filter from createDisparityWLSFilterGeneric(true).

    It is the disparity the left-right check compared against (the right view's winner-takes-all,
    with subpixel refinement, before any fill or median), indexed by right-image pixel, negated:
    the right pixel x_r matches left pixel x_r + d and gets -d. CV_16S holding -d * 16 by default,
    or CV_32F pixels when `disparity` has the fixed type CV_32F (as compute()). Pixels without a
    disparity get -(minDisparity + numDisparities) (* 16), the invalid value of a right matcher
    whose range is [-(minDisparity + numDisparities - 1), -minDisparity]. compute() computes it
    anyway for the check: this call only converts it.
    @param disparity output, the input size (a UMat stays on the device)
    @throws cv::Exception if compute() has not run, or ran with the check off
    (disp12MaxDiff < 0), which computes no right view
    */
    CV_WRAP virtual void getRightDisparity(OutputArray disparity) const = 0;
};

}}  // namespace cv::dt

#endif
