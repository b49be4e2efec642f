// SPDX-License-Identifier: Apache-2.0
// The learned edge-weight stage: a HED-style CNN (docs/weights-format.md) whose fused output
// replaces the classical edge weights of stages::edgeWeights. Every layer has a C++ reference
// (Eigen) on Mats and an OpenCL kernel (cl/cnn.cl) on UMats, enqueued on the current OpenCL
// context's queue without host synchronisation.
//
// Feature maps, everywhere: CV_32F, continuous, CHW with `rows = C * H`, `cols = W`; plane c is
// rows [c*H, (c+1)*H). A batch of N images (the device layers' `batch`): NCHW, `rows = N * C * H`,
// plane c of image n is rows [(n*C + c)*H, (n*C + c + 1)*H); a batched layer computes every
// image with exactly the float operations of the same layer on that image alone. Where a
// layer takes `outImageRows` (> 0), image n of its output starts at row n * outImageRows (a
// view into a larger map, e.g. the side maps' concatenation); 0: the images back to back.
// Resampling follows PyTorch's bilinear `align_corners=False` (no
// antialias): src = (dst + 0.5) * in/out - 0.5, clamped to [0, in-1].
#ifndef OPENCV_DT_EDGE_CNN_HPP
#define OPENCV_DT_EDGE_CNN_HPP

#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace cv { namespace dt {

// ---- the layers, exposed for the tests ---------------------------------------------------
namespace cnn {

/** 8UC1/8UC3 (BGR) image -> 3-plane half-resolution network input ((w+1)/2 x (h+1)/2): channel
c of the model is image channel `srcChannel[c]` (8UC1: always 0), x = (pixel - mean[c]) * scale
per pixel, then bilinear downsampling on the floats. */
void inputLayer(const Mat& img, const int srcChannel[3], const float mean[3], float scale,
                Mat& out);
void inputLayer(const UMat& img, const int srcChannel[3], const float mean[3], float scale,
                UMat& out);

/** 3x3 convolution, zero padding 1, + bias, ReLU. `weight`: CV_32F, cout x (cin*9) (PyTorch's
[out, in, 3, 3] flattened); `bias`: CV_32F, 1 x cout. */
void conv3x3Relu(const Mat& in, int cin, const Mat& weight, const Mat& bias, Mat& out);
enum Conv3x3Kernel
{
    CONV3X3_AUTO = 0,   //!< the device's choice: CONV3X3_VECTOR on CPUs, else CONV3X3_TILED
    CONV3X3_TILED = 1,  //!< work-groups share an input tile in local memory (GPUs)
    CONV3X3_VECTOR = 2  //!< vector of pixels per work-item, no local memory (CPUs)
};
void conv3x3Relu(const UMat& in, int cin, const UMat& weight, const UMat& bias, UMat& out,
                 int kernel = CONV3X3_AUTO, int batch = 1);

/** 2x2 max-pool, stride 2, floor: out = in/2 in each dimension. Planes are independent: a batch
of N images of C channels is `channels` = N * C. */
void maxPool2(const Mat& in, int channels, Mat& out);
void maxPool2(const UMat& in, int channels, UMat& out);

/** ACT_SIGMOID_EXP: exp(-sigma * sigmoid(z)); ACT_SIGMOID_SCALE: sigma * sigmoid(z) (a prior
model's exponent, see priorWeights). */
enum Activation
{
    ACT_NONE = 0,
    ACT_SIGMOID_EXP = 1,
    ACT_SIGMOID_SCALE = 2
};

/** 1x1 convolution + bias (+ activation). `weight`: cout x cin; `bias`: 1 x cout. `out` may be
a preallocated view (rows = cout * H) into a larger map, e.g. the concatenation of side maps. */
void conv1x1(const Mat& in, int cin, const Mat& weight, const Mat& bias, int act, float sigma,
             Mat& out);
void conv1x1(const UMat& in, int cin, const UMat& weight, const UMat& bias, int act, float sigma,
             UMat& out, int batch = 1, int outImageRows = 0);

/** Bilinear resize (align_corners=False) of every plane to `size`. `out` may be a preallocated
view of rows = channels * size.height. */
void resizeBilinear(const Mat& in, int channels, Size size, Mat& out);
void resizeBilinear(const UMat& in, int channels, Size size, UMat& out, int batch = 1,
                    int outImageRows = 0);

/** A prior model's weights (docs/weights-format.md), in place: `wHor`, `wVert` (CV_32F, the
size of `img`, 8UC1 or 8UC3) hold the exponents s and become
W = exp(-s * (a + b * sum_c |I_c(p) - I_c(q)|)), the classical weights (stages::edgeWeights with
a = sqrt(2)/sigma_s, b = sqrt(2)/sigma_c) raised to the power s; 0 where q is missing. */
void priorWeights(const Mat& img, float a, float b, Mat& wHor, Mat& wVert);
void priorWeights(const UMat& img, float a, float b, UMat& wHor, UMat& wVert);

}  // namespace cnn

// ---- the network ----------------------------------------------------------------------------
class EdgeCnn
{
public:
    /** Loads and validates a weights file; throws cv::Exception naming the file (and the tensor
    where it applies) and saying what was expected. */
    static std::shared_ptr<const EdgeCnn> load(const std::string& path);
    static std::shared_ptr<const EdgeCnn> loadFromMemory(const std::vector<uchar>& bytes,
                                                         const std::string& sourceName);

    std::string architecture() const;  //!< metadata "architecture"
    std::string source() const;        //!< path or sourceName
    std::string info() const;  //!< one line: architecture, stages/widths, parameters, source
    const std::map<std::string, std::string>& metadata() const;  //!< all of __metadata__
    /** The matcher parameters the model was trained with (metadata alpha, census_window),
    empty where the file does not give them. */
    std::optional<double> trainedAlpha() const { return trainedAlpha_; }
    std::optional<int> trainedCensusWindow() const { return trainedCensusWindow_; }
    int numStages() const { return int(stages_.size()); }
    /** Smallest image width/height the network accepts (each stage's map must be at least 1x1). */
    int minImageSize() const;

    /** Bytes of this network's weights uploaded to the OpenCL context `context` (a
    cv::ocl::Context::ptr()); 0 when they are not there. */
    size_t deviceMemoryUsage(void* context) const;

    /** Full-resolution W_hor, W_vert (CV_32F, the size of `img`, 8UC1 or 8UC3 BGR).
    `conv3x3Kernel`: a cnn::Conv3x3Kernel (tests and benchmarks; the default is the device's). */
    void edgeWeights(const Mat& img, Mat& wHor, Mat& wVert) const;  // C++ reference (Eigen)
    void edgeWeights(const UMat& img, UMat& wHor, UMat& wVert,      // OpenCL, no host sync
                     int conv3x3Kernel = cnn::CONV3X3_AUTO) const;

    /** The weights of two images of the same size (both views of a frame): on the device one
    forward pass on the batch of two (one launch per layer for both), with results identical to
    edgeWeights() on each image alone; on the host edgeWeights() twice. */
    void edgeWeightsPair(const Mat& a, const Mat& b, Mat& wHorA, Mat& wVertA, Mat& wHorB,
                         Mat& wVertB) const;
    void edgeWeightsPair(const UMat& a, const UMat& b, UMat& wHorA, UMat& wVertA, UMat& wHorB,
                         UMat& wVertB, int conv3x3Kernel = cnn::CONV3X3_AUTO) const;

    struct Layer
    {
        int cin = 0, cout = 0;
        Mat weight;  //!< cout x cin*k*k
        Mat bias;    //!< 1 x cout
    };
    struct Stage
    {
        std::vector<Layer> convs;  //!< 3x3 + ReLU
        Layer side;                //!< 1x1 to 8 maps, upsampled bilinearly
    };

    EdgeCnn() = default;  // use load(); public only for std::make_shared

private:
    struct HostWeights;
    struct DeviceWeights;
    std::shared_ptr<DeviceWeights> deviceWeights() const;
    void srcChannels(int imgChannels, int map[3]) const;

    std::string source_;
    std::map<std::string, std::string> metadata_;
    std::vector<Stage> stages_;
    Layer fuse_;
    float mean_[3] = { 0, 0, 0 };
    float inputScale_ = 1.0f, sigma_ = 1.0f;
    bool rgb_ = true;
    bool prior_ = false;             //!< metadata prior = "classical": the fuse layer gives
                                     //!< exponents s = sigma * sigmoid(z), W = W_classical^s
    float priorA_ = 0, priorB_ = 0;  //!< the classical weights' coefficients (priorWeights)
    std::optional<double> trainedAlpha_;
    std::optional<int> trainedCensusWindow_;
    int64_t parameterCount_ = 0;                      //!< reported by info()
    std::shared_ptr<const HostWeights> hostWeights_;  //!< the layers' Mats, grouped for forward()

    mutable std::mutex mutex_;
    mutable std::map<void*, std::shared_ptr<DeviceWeights>> device_;  //!< per OpenCL context

    friend struct EdgeCnnLoader;
};

}}  // namespace cv::dt

#endif
