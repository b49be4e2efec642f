// SPDX-License-Identifier: Apache-2.0
// StereoDTMatcherImpl: parameters, checked setters, FileStorage, the choice of the OpenCL or the
// C++ path and the per-size buffers. The arithmetic is in the stages (see pipeline.hpp).
#include "opencv_dt/stereo_dt_matcher.hpp"

#include "builtin_model.hpp"
#include "ocl/device.hpp"
#include "ocl/program.hpp"
#include "pipeline.hpp"
#include "volume_limits.hpp"

#include <opencv2/core/utility.hpp>

#include <climits>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

namespace cv { namespace dt {

namespace {

const char* const kName = "StereoDTMatcher";
const char* const kBuiltinPrefix = "builtin:";

// The embedded default model, parsed and validated once per process.
std::shared_ptr<const EdgeCnn> builtinCnn()
{
    static const std::shared_ptr<const EdgeCnn> cnn = [] {
        const BuiltinModel b = builtinModel();
        return EdgeCnn::loadFromMemory(std::vector<uchar>(b.data, b.data + b.size),
                                       std::string(kBuiltinPrefix) + b.name);
    }();
    return cnn;
}

// The 16-bit output holds disparity * 16, so every disparity must fit in [-2048, 2047].
const int kMaxAbsDisparity = 2047;
// Each image dimension: the fill's distances are 16-bit (cl/lr_check.cl), and below it every row
// of the volume (width x numDisparities cells, padded) fits an int-indexed Mat/UMat row.
const int kMaxImageSide = 65535;
// The fused kernels pad numDisparities by less than 64 (ocl/tuning.hpp).
static_assert(int64_t(kMaxImageSide) * (2 * kMaxAbsDisparity + 64) <= INT_MAX,
              "a cost-volume row of the widest image must fit an int-indexed Mat row");
// A CV_32F map's byte offsets (y * step + 4 * x) are ints in the kernels.
const int kMaxImagePixels = INT_MAX / 4;
// The speckle filter's threshold, 16 * speckleRange, is an int.
const int kMaxSpeckleRange = std::numeric_limits<int>::max() / 16;

// The checked setters' one rule: a value out of range throws, with the value and the range
// (`message`), before anything changes.
void rejectIf(bool outOfRange, const std::string& message)
{
    if (outOfRange) CV_Error(Error::StsOutOfRange, message);
}

// Bytes of the allocations behind `mats`, each counted once (views share their parent's).
size_t umatBytes(const std::vector<const UMat*>& mats)
{
    std::set<const UMatData*> seen;
    size_t bytes = 0;
    for (const UMat* m : mats)
        if (m->u && seen.insert(m->u).second) bytes += m->u->size;
    return bytes;
}

}  // namespace

class StereoDTMatcherImpl CV_FINAL : public StereoDTMatcher
{
    using Lock = std::lock_guard<std::mutex>;

public:
    StereoDTMatcherImpl(int numDisparities, int minDisparity, int blockSize)
    {
        setNumDisparities(numDisparities);
        setMinDisparity(minDisparity);
        setBlockSize(blockSize);
    }

    ~StereoDTMatcherImpl() CV_OVERRIDE
    {
        // Release device buffers inside the context that owns them.
        if (oclTarget_.kind == ocl::Target::OWN_CONTEXT)
        {
            ocl::TargetScope scope(oclTarget_);
            releaseDeviceBuffers();
        }
    }

    void compute(InputArray left, InputArray right, OutputArray disparity) CV_OVERRIDE
    {
        Lock lock(mutex_);
        const Size size = validate(left, right);
        const int dtype = outputType(disparity);
        PipelineParams p = pipelineParams();
        // The built-in model is not a file the caller vetted: where it cannot run (images
        // smaller than its stages need; validate() lets only the built-in model through), the
        // classical weights take over instead of an error.
        if (p.cnn && std::min(size.width, size.height) < p.cnn->minImageSize()) p.cnn = nullptr;

        const ocl::Target target = ocl::selectTarget(executionMode_);
        deviceInfo_ = target.info;
        last_ = LastFrame();  // nothing to read back until this frame is through
        stageTimes_.clear();
        stageDeviceTimes_.clear();
        Profiler profiler;
        if (profiling_) startProfiling(target, profiler, p);
        if (target.kind == ocl::Target::REFERENCE)
        {
            checkHostVolume(size, p.range.numDisparities, hostMemoryBytes());
            const Mat& d = frameDisparity(left.getMat(), right.getMat(), p, refBuffers_);
            disparity.create(size, dtype);
            Mat out = disparity.getMat();
            finish(d, p, refBuffers_, out);
        }
        else
        {
            useContext(target);
            if (target.kind == ocl::Target::OPENCV_CONTEXT)
                computeInOpenCVContext(left, right, p, size, dtype, disparity);
            else
                computeInOwnContext(left, right, p, size, dtype, disparity);
        }
        last_ = LastFrame{ true, target.kind, p.range, size, p.lrCheck, p.confidence };
    }

    void setConfidenceEnabled(bool v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        confidenceEnabled_ = v;
    }
    bool getConfidenceEnabled() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return confidenceEnabled_;
    }

    void getConfidenceMap(OutputArray confidence) const CV_OVERRIDE
    {
        Lock lock(mutex_);
        // The last compute() alone decides (the header's contract), not the current setting.
        if (!last_.valid)
            CV_Error(Error::StsError,
                     "StereoDTMatcher::getConfidenceMap: no confidence map yet: no compute() has "
                     "completed; call setConfidenceEnabled(true) before compute()");
        if (!last_.confidence)
            CV_Error(Error::StsError,
                     "StereoDTMatcher::getConfidenceMap: no confidence map yet: the confidence map "
                     "is off for the last compute(); call setConfidenceEnabled(true) before "
                     "compute()");
        if (last_.kind == ocl::Target::REFERENCE)
            refBuffers_.confidence.copyTo(confidence);
        else if (last_.kind == ocl::Target::OPENCV_CONTEXT)
            oclBuffers_.confidence.copyTo(confidence);
        else
        {
            confidence.create(last_.size, CV_32F);
            Mat out = confidence.getMat();
            ocl::TargetScope scope(oclTarget_);
            oclBuffers_.confidence.copyTo(out);
        }
    }

    void getRightDisparity(OutputArray disparity) const CV_OVERRIDE
    {
        Lock lock(mutex_);
        if (!last_.valid)
            CV_Error(Error::StsError,
                     "StereoDTMatcher::getRightDisparity: no right view yet; call compute() first");
        if (!last_.lrCheck)
            CV_Error(Error::StsError,
                     "StereoDTMatcher::getRightDisparity: the last compute() ran without the "
                     "left-right check (disp12MaxDiff < 0), which computes no right view; set "
                     "disp12MaxDiff >= 0");
        const int dtype = outputType(disparity);
        if (last_.kind == ocl::Target::OPENCV_CONTEXT && disparity.isUMat())
        {
            disparity.create(last_.size, dtype);
            UMat out = disparity.getUMat();
            stages::toOutput(oclBuffers_.dispRight, last_.range, out, true);
            return;
        }
        disparity.create(last_.size, dtype);
        Mat out = disparity.getMat();
        if (last_.kind == ocl::Target::REFERENCE)
        {
            stages::toOutput(refBuffers_.dispRight, last_.range, out, true);
            return;
        }
        ocl::TargetScope scope(oclTarget_);  // no-op in OpenCV's context
        rightOut_.create(last_.size, dtype);
        stages::toOutput(oclBuffers_.dispRight, last_.range, rightOut_, true);
        rightOut_.copyTo(out);
    }

    // ---- cv::StereoMatcher ----
    int getMinDisparity() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return minDisparity_;
    }
    void setMinDisparity(int v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(v < -kMaxAbsDisparity || v > kMaxAbsDisparity,
                 cv::format("StereoDTMatcher: minDisparity = %d is out of range; expected "
                            "[-%d, %d]",
                            v, kMaxAbsDisparity, kMaxAbsDisparity));
        minDisparity_ = v;
    }
    int getNumDisparities() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return numDisparities_;
    }
    void setNumDisparities(int v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(v < 1 || v > 2 * kMaxAbsDisparity,
                 cv::format("StereoDTMatcher: numDisparities = %d is out of range; expected "
                            "1..%d (any value, not only multiples of 16)",
                            v, 2 * kMaxAbsDisparity));
        numDisparities_ = v;
    }
    int getBlockSize() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return blockSize_;
    }
    void setBlockSize(int v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(v < 3 || v > 7 || v % 2 == 0,
                 cv::format("StereoDTMatcher: blockSize (census window) = %d; expected an odd "
                            "size 3, 5 or 7 (a 7x7 census has 48 bits)",
                            v));
        blockSize_ = v;
    }
    int getSpeckleWindowSize() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return speckleWindowSize_;
    }
    void setSpeckleWindowSize(int v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(v < 0,
                 cv::format("StereoDTMatcher: speckleWindowSize = %d; expected >= 0 (0 = off)", v));
        speckleWindowSize_ = v;
    }
    int getSpeckleRange() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return speckleRange_;
    }
    void setSpeckleRange(int v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(v < 0 || v > kMaxSpeckleRange,
                 cv::format("StereoDTMatcher: speckleRange = %d; expected 0..%d (the filter "
                            "compares 16 * speckleRange, an int)",
                            v, kMaxSpeckleRange));
        speckleRange_ = v;
    }
    int getDisp12MaxDiff() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return disp12MaxDiff_;
    }
    void setDisp12MaxDiff(int v) CV_OVERRIDE  // < 0: check and fill off
    {
        Lock lock(mutex_);
        disp12MaxDiff_ = v;
    }

    // ---- own parameters ----
    double getAlpha() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return alpha_;
    }
    void setAlpha(double v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(!(v >= 0.0 && v <= 1.0),
                 cv::format("StereoDTMatcher: alpha = %g; expected a value in [0, 1]", v));
        alpha_ = v;
    }
    double getSigmaSpatial() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return sigmaSpatial_;
    }
    void setSigmaSpatial(double v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        checkSigma(v, "sigmaSpatial");
        sigmaSpatial_ = v;
    }
    double getSigmaColor() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return sigmaColor_;
    }
    void setSigmaColor(double v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        checkSigma(v, "sigmaColor");
        sigmaColor_ = v;
    }
    int getDTIterations() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return dtIterations_;
    }
    void setDTIterations(int v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(v < 1 || v > 16,
                 cv::format("StereoDTMatcher: DT iterations = %d; expected 1..16", v));
        dtIterations_ = v;
    }
    int getMedianSize() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return medianSize_;
    }
    void setMedianSize(int v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(v != 0 && v != 1 && v != 3 && v != 5,
                 cv::format("StereoDTMatcher: median size = %d; expected 0 or 1 (off), 3 or 5", v));
        medianSize_ = v;
    }
    bool getSubpixel() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return subpixel_;
    }
    void setSubpixel(bool v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        subpixel_ = v;
    }
    bool getFillSmoothing() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return fillSmoothing_;
    }
    void setFillSmoothing(bool v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        fillSmoothing_ = v;
    }
    double getFillSmoothingConfidence() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return fillSmoothingConfidence_;
    }
    void setFillSmoothingConfidence(double v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(!(v >= 0.0 && v <= 1.0),
                 cv::format("StereoDTMatcher: fillSmoothingConfidence = %g; expected a peak ratio "
                            "in [0, 1] (0: off)",
                            v));
        fillSmoothingConfidence_ = v;
    }
    int getExecutionMode() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return executionMode_;
    }
    void setExecutionMode(int v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        rejectIf(v != EXEC_AUTO && v != EXEC_REFERENCE && v != EXEC_OPENCL,
                 cv::format("StereoDTMatcher: execution mode = %d; expected EXEC_AUTO (0), "
                            "EXEC_REFERENCE (1) or EXEC_OPENCL (2)",
                            v));
        executionMode_ = v;
    }
    String getDeviceInfo() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return deviceInfo_.empty() ? ocl::selectTarget(executionMode_).info : deviceInfo_;
    }

    void setWeights(const String& path) CV_OVERRIDE
    {
        Lock lock(mutex_);
        if (path.empty())
        {
            cnn_.reset();
            weightsPath_.clear();
            return;
        }
        if (path.rfind(kBuiltinPrefix, 0) == 0)
        {
            if (path != builtinWeights())
                CV_Error(
                    Error::StsBadArg,
                    cv::format("StereoDTMatcher::setWeights: '%s' is not a built-in model; this "
                               "library has '%s'",
                               path.c_str(), builtinWeights().c_str()));
            adopt(builtinCnn(), path);
            return;
        }
        adopt(EdgeCnn::load(path), path);
    }
    void setWeights(const std::vector<uchar>& bytes) CV_OVERRIDE
    {
        Lock lock(mutex_);
        adopt(EdgeCnn::loadFromMemory(bytes, "<memory>"), String());
    }
    String getWeightsInfo() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return cnn_ ? String(cnn_->info())
                    : cv::format("classical (sigmaSpatial %g, sigmaColor %g)", sigmaSpatial_,
                                 sigmaColor_);
    }

    void setProfiling(bool v) CV_OVERRIDE
    {
        Lock lock(mutex_);
        profiling_ = v;
    }
    bool getProfiling() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return profiling_;
    }
    std::vector<std::pair<String, double>> getStageTimes() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return stageTimes_;
    }
    std::vector<std::pair<String, double>> getStageDeviceTimes() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        return stageDeviceTimes_;
    }

    size_t getDeviceMemoryUsage() const CV_OVERRIDE
    {
        Lock lock(mutex_);
        if (!bufferContext_) return 0;  // no OpenCL compute() yet
        std::vector<const UMat*> held = oclBuffers_.all();
        held.insert(held.end(), { &oclLeft_, &oclRight_, &oclOut_, &rightOut_ });
        return umatBytes(held) + (cnn_ ? cnn_->deviceMemoryUsage(bufferContext_) : 0);
    }

    // ---- cv::Algorithm ----
    String getDefaultName() const CV_OVERRIDE { return kName; }

    void write(FileStorage& fs) const CV_OVERRIDE
    {
        Lock lock(mutex_);
        writeFormat(fs);
        fs << "name" << kName << "minDisparity" << minDisparity_ << "numDisparities"
           << numDisparities_ << "blockSize" << blockSize_ << "speckleWindowSize"
           << speckleWindowSize_ << "speckleRange" << speckleRange_ << "disp12MaxDiff"
           << disp12MaxDiff_ << "alpha" << alpha_ << "sigmaSpatial" << sigmaSpatial_ << "sigmaColor"
           << sigmaColor_ << "dtIterations" << dtIterations_ << "medianSize" << medianSize_
           << "subpixel" << int(subpixel_) << "fillSmoothing" << int(fillSmoothing_)
           << "fillSmoothingConfidence" << fillSmoothingConfidence_ << "executionMode"
           << executionMode_ << "confidenceEnabled" << int(confidenceEnabled_) << "weights"
           << weightsPath_;  // "" = classical, or weights given from memory
    }

    void read(const FileNode& fn) CV_OVERRIDE
    {
        Lock lock(mutex_);
        const FileNode nameNode = fn["name"];
        if (!nameNode.empty() && String(nameNode) != kName)
            CV_Error(Error::StsBadArg,
                     cv::format("StereoDTMatcher::read: the node holds '%s', expected '%s'",
                                String(nameNode).c_str(), kName));
        // Read into a copy through the checked setters: a bad value leaves *this unchanged.
        StereoDTMatcherImpl t(*this);
        // The model first: its matcher parameters are defaults that the explicit values override.
        const FileNode weights = fn["weights"];
        // A missing key keeps the current model; "" is the classical weights.
        if (weights.isString())
            t.setWeights(String(weights));
        else if (!weights.isNone())
            CV_Error(Error::StsParseError,
                     "StereoDTMatcher::read: 'weights' must be a path string");
        readInt(fn, "minDisparity", [&](int v) { t.setMinDisparity(v); });
        readInt(fn, "numDisparities", [&](int v) { t.setNumDisparities(v); });
        readInt(fn, "blockSize", [&](int v) { t.setBlockSize(v); });
        readInt(fn, "speckleWindowSize", [&](int v) { t.setSpeckleWindowSize(v); });
        readInt(fn, "speckleRange", [&](int v) { t.setSpeckleRange(v); });
        readInt(fn, "disp12MaxDiff", [&](int v) { t.setDisp12MaxDiff(v); });
        readReal(fn, "alpha", [&](double v) { t.setAlpha(v); });
        readReal(fn, "sigmaSpatial", [&](double v) { t.setSigmaSpatial(v); });
        readReal(fn, "sigmaColor", [&](double v) { t.setSigmaColor(v); });
        readInt(fn, "dtIterations", [&](int v) { t.setDTIterations(v); });
        readInt(fn, "medianSize", [&](int v) { t.setMedianSize(v); });
        readInt(fn, "subpixel", [&](int v) { t.setSubpixel(v != 0); });
        readInt(fn, "fillSmoothing", [&](int v) { t.setFillSmoothing(v != 0); });
        readReal(fn, "fillSmoothingConfidence", [&](double v) { t.setFillSmoothingConfidence(v); });
        readInt(fn, "executionMode", [&](int v) { t.setExecutionMode(v); });
        readInt(fn, "confidenceEnabled", [&](int v) { t.setConfidenceEnabled(v != 0); });
        copyParams(t);
    }

private:
    StereoDTMatcherImpl(const StereoDTMatcherImpl& o) : StereoDTMatcher() { copyParams(o); }

    void copyParams(const StereoDTMatcherImpl& o)
    {
        minDisparity_ = o.minDisparity_;
        numDisparities_ = o.numDisparities_;
        blockSize_ = o.blockSize_;
        speckleWindowSize_ = o.speckleWindowSize_;
        speckleRange_ = o.speckleRange_;
        disp12MaxDiff_ = o.disp12MaxDiff_;
        alpha_ = o.alpha_;
        sigmaSpatial_ = o.sigmaSpatial_;
        sigmaColor_ = o.sigmaColor_;
        dtIterations_ = o.dtIterations_;
        medianSize_ = o.medianSize_;
        subpixel_ = o.subpixel_;
        fillSmoothing_ = o.fillSmoothing_;
        fillSmoothingConfidence_ = o.fillSmoothingConfidence_;
        executionMode_ = o.executionMode_;
        profiling_ = o.profiling_;
        confidenceEnabled_ = o.confidenceEnabled_;
        cnn_ = o.cnn_;
        weightsPath_ = o.weightsPath_;
    }

    // Takes a loaded model and the matcher parameters it was trained with; nothing changes
    // unless every one of them is valid.
    void adopt(const std::shared_ptr<const EdgeCnn>& cnn, const String& path)
    {
        StereoDTMatcherImpl t(*this);
        if (const std::optional<double> alpha = cnn->trainedAlpha()) t.setAlpha(*alpha);
        if (const std::optional<int> census = cnn->trainedCensusWindow()) t.setBlockSize(*census);
        t.cnn_ = cnn;
        t.weightsPath_ = path;
        copyParams(t);
    }

    template <class F> static void readInt(const FileNode& fn, const char* key, F set)
    {
        const FileNode n = fn[key];
        if (n.empty()) return;
        if (!n.isInt())
            CV_Error(Error::StsParseError,
                     cv::format("StereoDTMatcher::read: '%s' must be an integer", key));
        set(int(n));
    }
    template <class F> static void readReal(const FileNode& fn, const char* key, F set)
    {
        const FileNode n = fn[key];
        if (n.empty()) return;
        if (!n.isReal() && !n.isInt())
            CV_Error(Error::StsParseError,
                     cv::format("StereoDTMatcher::read: '%s' must be a number", key));
        set(double(n));
    }

    // The classical weights' coefficients sqrt(2)/sigma are floats: the range keeps them finite
    // and normal (stages::kMinSigma, kMaxSigma).
    static void checkSigma(double v, const char* what)
    {
        rejectIf(!(v >= stages::kMinSigma && v <= stages::kMaxSigma),
                 cv::format("StereoDTMatcher: %s = %g; expected a value in [%g, %g]", what, v,
                            stages::kMinSigma, stages::kMaxSigma));
    }

    Size validate(InputArray left, InputArray right) const
    {
        if (left.empty() || right.empty())
            CV_Error(Error::StsBadArg, cv::format("StereoDTMatcher::compute: the %s image is empty",
                                                  left.empty() ? "left" : "right"));
        const Size ls = left.size(), rs = right.size();
        if (ls != rs)
            CV_Error(Error::StsUnmatchedSizes,
                     cv::format("StereoDTMatcher::compute: the left image is %dx%d and the right "
                                "%dx%d; both must have the same size",
                                ls.width, ls.height, rs.width, rs.height));
        if (left.type() != right.type())
            CV_Error(Error::StsUnmatchedFormats,
                     cv::format("StereoDTMatcher::compute: the left image is %s and the right %s; "
                                "both must have the same type (CV_8UC1 or CV_8UC3)",
                                typeToString(left.type()).c_str(),
                                typeToString(right.type()).c_str()));
        if (left.depth() != CV_8U || (left.channels() != 1 && left.channels() != 3))
            CV_Error(Error::StsUnsupportedFormat,
                     cv::format("StereoDTMatcher::compute: the images are %s; expected CV_8UC1 or "
                                "CV_8UC3 (BGR)",
                                typeToString(left.type()).c_str()));
        if (left.dims() > 2)
            CV_Error(Error::StsBadArg, "StereoDTMatcher::compute: expected 2-D images");
        if (ls.width > kMaxImageSide || ls.height > kMaxImageSide)
            CV_Error(Error::StsBadSize,
                     cv::format("StereoDTMatcher::compute: the images are %dx%d; each dimension "
                                "must be at most %d pixels",
                                ls.width, ls.height, kMaxImageSide));
        if (int64_t(ls.width) * ls.height > kMaxImagePixels)
            CV_Error(Error::StsBadSize,
                     cv::format("StereoDTMatcher::compute: the images are %dx%d = %lld pixels; at "
                                "most %d pixels (the kernels address a CV_32F map with 32-bit "
                                "offsets)",
                                ls.width, ls.height, (long long)ls.width * ls.height,
                                kMaxImagePixels));
        if (numDisparities_ >= ls.width)
            CV_Error(
                Error::StsOutOfRange,
                cv::format("StereoDTMatcher::compute: numDisparities = %d must be smaller than "
                           "the image width %d",
                           numDisparities_, ls.width));
        if (cnn_ && weightsPath_ != builtinWeights() &&
            std::min(ls.width, ls.height) < cnn_->minImageSize())
            CV_Error(
                Error::StsBadSize,
                cv::format("StereoDTMatcher::compute: the images are %dx%d; the edge CNN of %s "
                           "needs at least %d pixels in each dimension",
                           ls.width, ls.height, cnn_->source().c_str(), cnn_->minImageSize()));
        const int dmin = minDisparity_, dmax = minDisparity_ + numDisparities_ - 1;
        if (dmin <= -ls.width || dmax >= ls.width || dmax > kMaxAbsDisparity)
            CV_Error(Error::StsOutOfRange,
                     cv::format("StereoDTMatcher::compute: the disparity range [%d, %d] "
                                "(minDisparity, minDisparity + numDisparities - 1) must lie within "
                                "(-%d, %d) for images %d pixels wide, and within [-%d, %d]",
                                dmin, dmax, ls.width, ls.width, ls.width, kMaxAbsDisparity,
                                kMaxAbsDisparity));
        return ls;
    }

    static int outputType(OutputArray disparity)
    {
        if (!disparity.fixedType()) return CV_16S;
        const int t = disparity.type();
        if (t != CV_16SC1 && t != CV_32FC1)
            CV_Error(Error::StsUnsupportedFormat,
                     cv::format("StereoDTMatcher::compute: the output has fixed type %s; expected "
                                "CV_16SC1 (disparity*16) or CV_32FC1 (pixels)",
                                typeToString(t).c_str()));
        return t;
    }

    // The volume is the largest buffer: refuse sizes the device cannot hold, with numbers.
    static void checkVolumeFits(Size size, int numDisparities)
    {
        const cv::ocl::Device& dev = cv::ocl::Device::getDefault();
        const double bytes = double(volumeBytes(size, numDisparities));
        const double limit = double(dev.maxMemAllocSize());
        if (bytes > limit || bytes > 0.9 * double(dev.globalMemSize()))
            CV_Error(Error::StsNoMem,
                     cv::format("StereoDTMatcher::compute: the cost volume (%dx%d pixels x %d "
                                "disparities x 4 bytes = %.0f bytes) exceeds what device '%s' can "
                                "allocate (one buffer at most %.0f bytes, %.0f bytes in all); "
                                "reduce numDisparities or the image size",
                                size.width, size.height, numDisparities, bytes, dev.name().c_str(),
                                limit, double(dev.globalMemSize())));
    }

    PipelineParams pipelineParams() const
    {
        PipelineParams p;
        p.range.minDisparity = minDisparity_;
        p.range.numDisparities = numDisparities_;
        p.censusWindow = blockSize_;
        p.alpha = float(alpha_);
        p.sigmaSpatial = float(sigmaSpatial_);
        p.sigmaColor = float(sigmaColor_);
        p.dtIterations = dtIterations_;
        p.subpixel = subpixel_;
        p.lrCheck = disp12MaxDiff_ >= 0;
        p.fillSmoothing = fillSmoothing_;
        p.fillSmoothingConfidence = float(fillSmoothingConfidence_);
        p.maxDiff = float(std::max(disp12MaxDiff_, 0));
        p.medianSize = medianSize_ >= 3 ? medianSize_ : 0;
        p.confidence = confidenceEnabled_;
        p.cnn = cnn_.get();
        return p;
    }

    // Speckle filter (host, OpenCV's), then the conversion into `out`. The speckles' pixels get
    // no disparity and no confidence.
    template <class M> void finish(const M& disp, const PipelineParams& p, Buffers<M>& buf, M& out)
    {
        if (speckleWindowSize_ > 0)
        {
            // filterSpeckles works on the 16x map; remove what it marks from the float map.
            Mat f = _InputArray(disp).getMat().clone(), d16(f.size(), CV_16S);
            stages::toOutput(f, p.range, d16);
            const short inv = short((p.range.minDisparity - 1) * 16);
            cv::filterSpeckles(d16, inv, speckleWindowSize_, 16 * speckleRange_, speckleBuf_);
            const Mat removed = d16 == inv;
            f.setTo(p.range.invalid(), removed);
            if (p.confidence) buf.confidence.setTo(Scalar::all(0), removed);
            M fm;
            f.copyTo(fm);
            stages::toOutput(fm, p.range, out);
            return;
        }
        stages::toOutput(disp, p.range, out);
    }

    // Per call: what profiling records (p.mark) while compute() runs.
    struct Profiler
    {
        TickMeter clock;
        std::map<std::string, int> seen;
        std::unique_ptr<ocl::KernelTimer> kernelTimer;
    };

    // Profiling only: kernels then run one at a time, timed by profiling events.
    void startProfiling(const ocl::Target& target, Profiler& prof, PipelineParams& p)
    {
        const bool device = target.kind != ocl::Target::REFERENCE;
        if (device) prof.kernelTimer.reset(new ocl::KernelTimer);
        prof.clock.start();
        p.mark = [this, device, &prof](const char* stage, bool perView) {
            if (device) cv::ocl::finish();
            prof.clock.stop();
            const int n = prof.seen[stage]++;  // per-view stages run for the left view first
            const String name =
                perView ? String(n == 0 ? "left view: " : "right view: ") + stage : String(stage);
            stageTimes_.emplace_back(name, prof.clock.getTimeMilli());
            if (prof.kernelTimer) stageDeviceTimes_.emplace_back(name, prof.kernelTimer->take());
            prof.clock.reset();
            prof.clock.start();
        };
    }

    // The device buffers belong to one context: those of another are dropped.
    void useContext(const ocl::Target& target)
    {
        void* context = target.kind == ocl::Target::OWN_CONTEXT
                            ? target.own.getContext().ptr()
                            : cv::ocl::Context::getDefault().ptr();
        if (context != bufferContext_)
        {
            releaseDeviceBuffers();
            bufferContext_ = context;
        }
        oclTarget_ = target;
    }

    void releaseDeviceBuffers()
    {
        oclBuffers_ = Buffers<UMat>();
        oclLeft_.release();
        oclRight_.release();
        oclOut_.release();
        rightOut_.release();
    }

    // A UMat input as it is; a Mat uploaded into `upload`, reused from frame to frame (wrapping
    // it with getUMat() would allocate a device buffer per frame).
    static UMat deviceInput(InputArray in, UMat& upload)
    {
        if (in.isUMat()) return in.getUMat();
        in.copyTo(upload);
        return upload;
    }

    // UMats in and out: only enqueues (see the header's "Video"); a Mat output waits.
    void computeInOpenCVContext(InputArray left, InputArray right, const PipelineParams& p,
                                Size size, int dtype, OutputArray disparity)
    {
        checkVolumeFits(size, p.range.numDisparities);
        const UMat& d = frameDisparity(deviceInput(left, oclLeft_), deviceInput(right, oclRight_),
                                       p, oclBuffers_);
        if (disparity.isUMat())
        {
            disparity.create(size, dtype);
            UMat out = disparity.getUMat();
            finish(d, p, oclBuffers_, out);
            return;
        }
        oclOut_.create(size, dtype);
        finish(d, p, oclBuffers_, oclOut_);
        oclOut_.copyTo(disparity);  // the one download
    }

    // Our own context: OpenCV has no device, so the caller's arrays live in host memory.
    void computeInOwnContext(InputArray left, InputArray right, const PipelineParams& p, Size size,
                             int dtype, OutputArray disparity)
    {
        const Mat lm = left.getMat(), rm = right.getMat();
        disparity.create(size, dtype);
        Mat out = disparity.getMat();
        ocl::TargetScope scope(oclTarget_);
        checkVolumeFits(size, p.range.numDisparities);
        lm.copyTo(oclLeft_);  // the one upload
        rm.copyTo(oclRight_);
        const UMat& d = frameDisparity(oclLeft_, oclRight_, p, oclBuffers_);
        oclOut_.create(size, dtype);
        finish(d, p, oclBuffers_, oclOut_);
        oclOut_.copyTo(out);  // the one download
    }

    // What the last compute() left to read back (getConfidenceMap, getRightDisparity).
    struct LastFrame
    {
        bool valid = false;
        ocl::Target::Kind kind = ocl::Target::REFERENCE;
        stages::DisparityRange range;
        Size size;
        bool lrCheck = false, confidence = false;
    };

    int minDisparity_ = 0, numDisparities_ = 128, blockSize_ = 7;
    int speckleWindowSize_ = 0, speckleRange_ = 0, disp12MaxDiff_ = 1;
    double alpha_ = 0.43, sigmaSpatial_ = 60.0, sigmaColor_ = 60.0;
    int dtIterations_ = 1, medianSize_ = 5;
    bool subpixel_ = true;
    bool fillSmoothing_ = true;
    double fillSmoothingConfidence_ = 0.0;
    int executionMode_ = EXEC_AUTO;
    bool profiling_ = false;
    bool confidenceEnabled_ = false;
    std::shared_ptr<const EdgeCnn> cnn_;
    String weightsPath_;
    std::vector<std::pair<String, double>> stageTimes_, stageDeviceTimes_;

    String deviceInfo_;
    Buffers<Mat> refBuffers_;
    Buffers<UMat> oclBuffers_;
    ocl::Target oclTarget_;
    void* bufferContext_ = nullptr;
    UMat oclLeft_, oclRight_, oclOut_;
    mutable UMat rightOut_;  // getRightDisparity's conversion, when it must download
    LastFrame last_;
    Mat speckleBuf_;
    // One compute() or parameter call at a time per matcher (the header's thread-safety note):
    // compute() uses the buffers above and the parameters throughout.
    mutable std::mutex mutex_;
};

Ptr<StereoDTMatcher> StereoDTMatcher::create(int numDisparities, int minDisparity, int blockSize)
{
    // Classical weights: the built-in model beats them on KITTI only, not on the Middlebury
    // scenes (models/README.md), so it is one call away (setWeights(builtinWeights())) rather
    // than the default.
    return makePtr<StereoDTMatcherImpl>(numDisparities, minDisparity, blockSize);
}

String StereoDTMatcher::builtinWeights()
{
    return String(kBuiltinPrefix) + builtinModel().name;
}

Ptr<StereoDTMatcher> StereoDTMatcher::create(int numDisparities, const String& weightsFile)
{
    Ptr<StereoDTMatcher> m = makePtr<StereoDTMatcherImpl>(numDisparities, 0, 7);
    m->setWeights(weightsFile);
    return m;
}

}}  // namespace cv::dt
