// SPDX-License-Identifier: Apache-2.0
// The layers of the edge CNN: C++ references (Eigen im2col + GEMM) and their OpenCL kernels
// (cl/cnn.cl). Resampling and activations use exactly the kernels' float operations; the
// convolutions sum in another order, so they agree to rounding only.
#include "stages/edge_cnn.hpp"
#include "stages/stages.hpp"

#include "ocl/program.hpp"
#include "ocl/tuning.hpp"

#include <Eigen/Core>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace cv { namespace dt { namespace cnn {

namespace {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using StridedMap = Eigen::Map<RowMat, 0, Eigen::OuterStride<>>;
using ConstStridedMap = Eigen::Map<const RowMat, 0, Eigen::OuterStride<>>;

// The kernels' tile and channels per work-item (cl/cnn.cl defaults).
constexpr int TW = 16, TH = 8, KO = 16;

size_t roundUp(size_t v, size_t m)
{
    return (v + m - 1) / m * m;
}

// How the 3x3 convolution runs on a device: the one place for its per-device tuning.
struct Conv3x3Plan
{
    bool vec;        // cnn_conv3x3_relu_vec, else the local-memory tiled cnn_conv3x3_relu
    int px, ko;      // vec: pixels per work-item; both: output channels per work-item
    int tw, th, ki;  // tiled: work-group TW x TH, input planes staged per barrier
    std::string options;
};

Conv3x3Plan makePlan(bool vec, int px, int ko, int tw, int th, int ki)
{
    Conv3x3Plan p{ vec, px, ko, tw, th, ki, ocl::define("KO", ko) };
    p.options += vec ? ocl::define("PX", px)
                     : ocl::define("TW", tw) + ocl::define("TH", th) + ocl::define("KI", ki);
    return p;
}

// A CPU gains nothing from local memory and pays for the barriers, so it runs the vector kernel
// (16 pixels x 8 channels per work-item); other devices the tiled kernel, whose tile serves the
// 9 taps of TW x TH work-items (docs/cnn.md has the measurements).
Conv3x3Plan conv3x3Plan(const cv::ocl::Device& dev, int kernel)
{
    const bool vec = kernel == CONV3X3_VECTOR ||
                     (kernel == CONV3X3_AUTO && (dev.type() & cv::ocl::Device::TYPE_CPU) != 0);
    return vec ? makePlan(true, 16, 8, 0, 0, 0) : makePlan(false, 0, KO, TW, TH, 1);
}

// Same operations as bilinear_coord() of cl/cnn.cl.
struct Coord
{
    int i0, i1;
    float l;
};

std::vector<Coord> coords(int in, int out)
{
    std::vector<Coord> c(size_t(std::max(out, 0)));
    const float scale = float(in) / float(out);
    for (int d = 0; d < out; ++d)
    {
        float s = (float(d) + 0.5f) * scale - 0.5f;
        s = std::min(std::max(s, 0.0f), float(in - 1));
        const int i = int(s);
        c[size_t(d)] = { i, std::min(i + 1, in - 1), s - float(i) };
    }
    return c;
}

inline float lerp2(float a, float b, float c, float d, float lx, float ly)
{
    const float top = (1.0f - lx) * a + lx * b;
    const float bot = (1.0f - lx) * c + lx * d;
    return (1.0f - ly) * top + ly * bot;
}

// Rows of a CHW map per plane; checks the layout.
int planeRows(int rows, int channels, const char* what)
{
    CV_Assert(channels > 0);
    if (rows % channels != 0)
        CV_Error(Error::StsBadSize, cv::format("opencv_dt: edge CNN %s: %d rows are not a multiple "
                                               "of %d channels",
                                               what, rows, channels));
    return rows / channels;
}

void checkLayer(const Mat& weight, const Mat& bias, int cin, int k)
{
    CV_Assert(weight.type() == CV_32F && weight.cols == cin * k * k && weight.rows > 0 &&
              weight.isContinuous());
    CV_Assert(bias.type() == CV_32F && bias.total() == size_t(weight.rows) && bias.isContinuous());
}

void checkLayer(const UMat& weight, const UMat& bias, int cin, int k)
{
    CV_Assert(weight.type() == CV_32F && weight.cols == cin * k * k && weight.rows > 0 &&
              weight.isContinuous());
    CV_Assert(bias.type() == CV_32F && bias.total() == size_t(weight.rows) && bias.isContinuous());
}

Mat continuous(const Mat& m)
{
    return m.isContinuous() ? m : m.clone();
}

// Batched device layers: rows of one image of the input (its `channels` planes of a batch of
// `batch`, rows = batch * channels * H), checked.
int imagePlaneRows(int rows, int channels, int batch, const char* what)
{
    CV_Assert(batch >= 1);
    return planeRows(rows, channels * batch, what);
}

// Creates (or keeps, when it is already that size) the output of a batched device layer whose
// image n starts at row n * imageRows (0: the images back to back, `rowsPerImage` each); returns
// the rows between images.
int createBatchOutput(UMat& out, int rowsPerImage, int cols, int batch, int imageRows)
{
    CV_Assert(batch >= 1 && (imageRows == 0 || imageRows >= rowsPerImage));
    const int step = imageRows ? imageRows : rowsPerImage;
    out.create((batch - 1) * step + rowsPerImage, cols, CV_32F);
    return step;
}

/** Checks inputLayer's arguments and creates its output: 3 planes at half resolution (their
size returned). */
template <class M> Size createInputOutput(const M& img, const int srcChannel[3], M& out)
{
    CV_Assert(img.depth() == CV_8U && (img.channels() == 1 || img.channels() == 3) && !img.empty());
    for (int c = 0; c < 3; ++c) CV_Assert(srcChannel[c] >= 0 && srcChannel[c] < img.channels());
    const Size half((img.cols + 1) / 2, (img.rows + 1) / 2);
    out.create(3 * half.height, half.width, CV_32F);
    return half;
}

}  // namespace

// ---- input -------------------------------------------------------------------------------------
void inputLayer(const Mat& img, const int srcChannel[3], const float mean[3], float scale, Mat& out)
{
    const int cn = img.channels();
    const Size half = createInputOutput(img, srcChannel, out);
    const int ow = half.width, oh = half.height;
    const std::vector<Coord> cx = coords(img.cols, ow), cy = coords(img.rows, oh);
    for (int y = 0; y < oh; ++y)
    {
        const uchar* r0 = img.ptr<uchar>(cy[size_t(y)].i0);
        const uchar* r1 = img.ptr<uchar>(cy[size_t(y)].i1);
        const float ly = cy[size_t(y)].l;
        for (int c = 0; c < 3; ++c)
        {
            const int m = srcChannel[c];
            float* o = out.ptr<float>(c * oh + y);
            for (int x = 0; x < ow; ++x)
            {
                const Coord& k = cx[size_t(x)];
                const float a = (float(r0[k.i0 * cn + m]) - mean[c]) * scale;
                const float b = (float(r0[k.i1 * cn + m]) - mean[c]) * scale;
                const float e = (float(r1[k.i0 * cn + m]) - mean[c]) * scale;
                const float d = (float(r1[k.i1 * cn + m]) - mean[c]) * scale;
                o[x] = lerp2(a, b, e, d, k.l, ly);
            }
        }
    }
}

void inputLayer(const UMat& img, const int srcChannel[3], const float mean[3], float scale,
                UMat& out)
{
    const int cn = img.channels();
    const Size half = createInputOutput(img, srcChannel, out);
    const int ow = half.width, oh = half.height;
    const int px = ocl::pixelVec(cv::ocl::Device::getDefault());  // pixels per work-item
    cv::ocl::Kernel k = ocl::getKernel("cnn", "cnn_input", ocl::define("PXR", px));
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(img), img.rows, img.cols, cn,
           cv::ocl::KernelArg::WriteOnlyNoSize(out), oh, ow, srcChannel[0], srcChannel[1],
           srcChannel[2], mean[0], mean[1], mean[2], scale);
    size_t global[2] = { size_t((ow + px - 1) / px), size_t(oh) };
    ocl::launch(k, "cnn_input", 2, global);
}

// ---- 3x3 convolution + ReLU --------------------------------------------------------------------
void conv3x3Relu(const Mat& in_, int cin, const Mat& weight, const Mat& bias, Mat& out)
{
    CV_Assert(in_.type() == CV_32F);
    checkLayer(weight, bias, cin, 3);
    const Mat in = continuous(in_);
    const int H = planeRows(in.rows, cin, "conv3x3 input"), W = in.cols, cout = weight.rows;
    Mat dst(cout * H, W, CV_32F);
    const int K = cin * 9;
    // im2col over chunks of rows (at most ~2M floats each), the chunks in parallel.
    const int byMemory = std::max(1, (1 << 21) / std::max(1, K * W));
    const int chunk = std::max(1, std::min(byMemory, (H + 3) / 4));
    const int nChunks = (H + chunk - 1) / chunk;
    const Eigen::Map<const RowMat> wm(weight.ptr<float>(), cout, K);
    const float* src = in.ptr<float>();
    const float* b = bias.ptr<float>();
    parallel_for_(Range(0, nChunks), [&](const Range& r) {
        RowMat col(K, chunk * W);
        for (int ch = r.start; ch < r.end; ++ch)
        {
            const int y0 = ch * chunk, y1 = std::min(H, y0 + chunk), n = (y1 - y0) * W;
            for (int ci = 0; ci < cin; ++ci)
                for (int dy = 0; dy < 3; ++dy)
                    for (int dx = 0; dx < 3; ++dx)
                    {
                        float* c = col.data() + size_t(ci * 9 + dy * 3 + dx) * size_t(col.cols());
                        for (int y = y0; y < y1; ++y)
                        {
                            const int sy = y + dy - 1;
                            float* cr = c + (y - y0) * W;
                            if (sy < 0 || sy >= H)
                            {
                                std::fill(cr, cr + W, 0.0f);
                                continue;
                            }
                            const float* s = src + size_t(ci * H + sy) * size_t(W);
                            for (int x = 0; x < W; ++x)
                            {
                                const int sx = x + dx - 1;
                                cr[x] = (sx >= 0 && sx < W) ? s[sx] : 0.0f;
                            }
                        }
                    }
            StridedMap om(dst.ptr<float>() + size_t(y0) * size_t(W), cout, n,
                          Eigen::OuterStride<>(Eigen::Index(H) * W));
            om.noalias() = wm * col.leftCols(n);
            for (int co = 0; co < cout; ++co)
            {
                float* o = om.row(co).data();
                for (int i = 0; i < n; ++i) o[i] = std::max(o[i] + b[co], 0.0f);
            }
        }
    });
    out = dst;
}

void conv3x3Relu(const UMat& in, int cin, const UMat& weight, const UMat& bias, UMat& out,
                 int kernel, int batch)
{
    CV_Assert(in.type() == CV_32F);
    checkLayer(weight, bias, cin, 3);
    const int H = imagePlaneRows(in.rows, cin, batch, "conv3x3 input"), W = in.cols,
              cout = weight.rows;
    out.create(batch * cout * H, W, CV_32F);
    CV_Assert(kernel == CONV3X3_AUTO || kernel == CONV3X3_TILED || kernel == CONV3X3_VECTOR);
    const Conv3x3Plan plan = conv3x3Plan(cv::ocl::Device::getDefault(), kernel);
    const char* name = plan.vec ? "cnn_conv3x3_relu_vec" : "cnn_conv3x3_relu";
    cv::ocl::Kernel k = ocl::getKernel("cnn", name, plan.options);
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(in), cv::ocl::KernelArg::WriteOnlyNoSize(out),
           cv::ocl::KernelArg::PtrReadOnly(weight), cv::ocl::KernelArg::PtrReadOnly(bias), cin,
           cout, H, W, batch);
    const size_t groups = size_t(batch) * size_t((cout + plan.ko - 1) / plan.ko);
    if (plan.vec)
    {
        size_t global[3] = { size_t((W + plan.px - 1) / plan.px), size_t(H), groups };
        ocl::launch(k, name, 3, global);
        return;
    }
    size_t global[3] = { roundUp(size_t(W), size_t(plan.tw)), roundUp(size_t(H), size_t(plan.th)),
                         groups };
    size_t local[3] = { size_t(plan.tw), size_t(plan.th), 1 };
    ocl::launch(k, name, 3, global, local);
}

// ---- 2x2 max-pool ------------------------------------------------------------------------------
void maxPool2(const Mat& in, int channels, Mat& out)
{
    CV_Assert(in.type() == CV_32F);
    const int H = planeRows(in.rows, channels, "max-pool input"), oh = H / 2, ow = in.cols / 2;
    out.create(channels * oh, ow, CV_32F);
    for (int c = 0; c < channels; ++c)
        for (int y = 0; y < oh; ++y)
        {
            const float* r0 = in.ptr<float>(c * H + 2 * y);
            const float* r1 = in.ptr<float>(c * H + 2 * y + 1);
            float* o = out.ptr<float>(c * oh + y);
            for (int x = 0; x < ow; ++x)
                o[x] = std::fmax(std::fmax(r0[2 * x], r0[2 * x + 1]),
                                 std::fmax(r1[2 * x], r1[2 * x + 1]));
        }
}

void maxPool2(const UMat& in, int channels, UMat& out)
{
    CV_Assert(in.type() == CV_32F);
    const int H = planeRows(in.rows, channels, "max-pool input"), oh = H / 2, ow = in.cols / 2;
    out.create(channels * oh, ow, CV_32F);
    const int px = ocl::pixelVec(cv::ocl::Device::getDefault());  // pixels per work-item
    cv::ocl::Kernel k = ocl::getKernel("cnn", "cnn_maxpool2", ocl::define("PXR", px));
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(in), H, cv::ocl::KernelArg::WriteOnlyNoSize(out), oh,
           ow, channels);
    size_t global[3] = { size_t((ow + px - 1) / px), size_t(oh), size_t(channels) };
    ocl::launch(k, "cnn_maxpool2", 3, global);
}

// ---- 1x1 convolution ---------------------------------------------------------------------------
void conv1x1(const Mat& in_, int cin, const Mat& weight, const Mat& bias, int act, float sigma,
             Mat& out)
{
    CV_Assert(in_.type() == CV_32F && act >= ACT_NONE && act <= ACT_SIGMOID_SCALE);
    checkLayer(weight, bias, cin, 1);
    const Mat in = continuous(in_);
    const int H = planeRows(in.rows, cin, "conv1x1 input"), W = in.cols, cout = weight.rows;
    out.create(cout * H, W, CV_32F);
    Mat dst = out.isContinuous() ? out : Mat(cout * H, W, CV_32F);
    const Eigen::Map<const RowMat> wm(weight.ptr<float>(), cout, cin);
    const float* b = bias.ptr<float>();
    const int n = H * W;
    // Columns in chunks, in parallel.
    const int chunk = std::max(1024, (n + 7) / 8);
    const int nChunks = (n + chunk - 1) / chunk;
    parallel_for_(Range(0, nChunks), [&](const Range& r) {
        for (int ch = r.start; ch < r.end; ++ch)
        {
            const int i0 = ch * chunk, m = std::min(n, i0 + chunk) - i0;
            ConstStridedMap im(in.ptr<float>() + i0, cin, m, Eigen::OuterStride<>(n));
            StridedMap om(dst.ptr<float>() + i0, cout, m, Eigen::OuterStride<>(n));
            om.noalias() = wm * im;
            for (int co = 0; co < cout; ++co)
            {
                float* o = om.row(co).data();
                for (int i = 0; i < m; ++i)
                {
                    float z = o[i] + b[co];
                    if (act == ACT_SIGMOID_EXP)
                    {
                        const float e = 1.0f / (1.0f + std::exp(-z));
                        z = std::exp(-sigma * e);
                        if (std::isnan(z)) z = 0.0f;  // weights gone NaN: no link (W = 0)
                    }
                    else if (act == ACT_SIGMOID_SCALE)
                        z = sigma * (1.0f / (1.0f + std::exp(-z)));
                    o[i] = z;
                }
            }
        }
    });
    if (dst.data != out.data) dst.copyTo(out);
}

void conv1x1(const UMat& in, int cin, const UMat& weight, const UMat& bias, int act, float sigma,
             UMat& out, int batch, int outImageRows)
{
    CV_Assert(in.type() == CV_32F && act >= ACT_NONE && act <= ACT_SIGMOID_SCALE);
    checkLayer(weight, bias, cin, 1);
    const int H = imagePlaneRows(in.rows, cin, batch, "conv1x1 input"), W = in.cols,
              cout = weight.rows;
    const int imageRows = createBatchOutput(out, cout * H, W, batch, outImageRows);
    // Output channels per work-item: at most the layer's (the side layers have 8, the fuse 2),
    // so that no work-item computes clamped duplicates.
    int ko = KO;
    while (ko > 1 && ko / 2 >= cout) ko /= 2;
    // Pixels per work-item: the device's vector width (ocl/tuning.hpp; 1 on GPUs).
    const int px = ocl::pixelVec(cv::ocl::Device::getDefault());
    cv::ocl::Kernel k =
        ocl::getKernel("cnn", "cnn_conv1x1", ocl::define("KO", ko) + ocl::define("PX1", px));
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(in), cv::ocl::KernelArg::WriteOnlyNoSize(out),
           cv::ocl::KernelArg::PtrReadOnly(weight), cv::ocl::KernelArg::PtrReadOnly(bias), cin,
           cout, H, W, act, sigma, batch, imageRows);
    size_t global[3] = { size_t((W + px - 1) / px), size_t(H),
                         size_t(batch) * size_t((cout + ko - 1) / ko) };
    ocl::launch(k, "cnn_conv1x1", 3, global);
}

// ---- a prior model's weights -------------------------------------------------------------------
namespace {

void checkPrior(int imgType, Size imgSize, int horType, Size horSize, int vertType, Size vertSize)
{
    CV_Assert((imgType == CV_8UC1 || imgType == CV_8UC3) && horType == CV_32F &&
              vertType == CV_32F && horSize == imgSize && vertSize == imgSize);
}

}  // namespace

void priorWeights(const Mat& img, float a, float b, Mat& wHor, Mat& wVert)
{
    checkPrior(img.type(), img.size(), wHor.type(), wHor.size(), wVert.type(), wVert.size());
    Mat sh, sv;
    stages::channelDifferences(img, sh, sv);
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
        {
            const int h = sh.at<int>(y, x), v = sv.at<int>(y, x);
            float& wh = wHor.at<float>(y, x);
            float& wv = wVert.at<float>(y, x);
            wh = h < 0 ? 0.0f : std::exp(-wh * (a + b * float(h)));
            wv = v < 0 ? 0.0f : std::exp(-wv * (a + b * float(v)));
            if (std::isnan(wh)) wh = 0.0f;  // exponents gone NaN: no link, as conv1x1
            if (std::isnan(wv)) wv = 0.0f;
        }
}

void priorWeights(const UMat& img, float a, float b, UMat& wHor, UMat& wVert)
{
    checkPrior(img.type(), img.size(), wHor.type(), wHor.size(), wVert.type(), wVert.size());
    cv::ocl::Kernel k = ocl::getKernel("cnn", "cnn_prior_weights");
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(img), img.channels(),
           cv::ocl::KernelArg::ReadWriteNoSize(wHor), cv::ocl::KernelArg::ReadWriteNoSize(wVert),
           img.rows, img.cols, a, b);
    size_t global[3] = { size_t(img.cols), size_t(img.rows), 2 };
    ocl::launch(k, "cnn_prior_weights", 3, global);
}

// ---- bilinear resize ---------------------------------------------------------------------------
void resizeBilinear(const Mat& in, int channels, Size size, Mat& out)
{
    CV_Assert(in.type() == CV_32F && size.width > 0 && size.height > 0 && in.cols > 0);
    const int H = planeRows(in.rows, channels, "resize input");
    CV_Assert(H > 0);
    out.create(channels * size.height, size.width, CV_32F);
    const std::vector<Coord> cx = coords(in.cols, size.width), cy = coords(H, size.height);
    for (int c = 0; c < channels; ++c)
        for (int y = 0; y < size.height; ++y)
        {
            const Coord& ky = cy[size_t(y)];
            const float* r0 = in.ptr<float>(c * H + ky.i0);
            const float* r1 = in.ptr<float>(c * H + ky.i1);
            float* o = out.ptr<float>(c * size.height + y);
            for (int x = 0; x < size.width; ++x)
            {
                const Coord& kx = cx[size_t(x)];
                o[x] = lerp2(r0[kx.i0], r0[kx.i1], r1[kx.i0], r1[kx.i1], kx.l, ky.l);
            }
        }
}

void resizeBilinear(const UMat& in, int channels, Size size, UMat& out, int batch, int outImageRows)
{
    CV_Assert(in.type() == CV_32F && size.width > 0 && size.height > 0 && in.cols > 0);
    const int H = imagePlaneRows(in.rows, channels, batch, "resize input");
    CV_Assert(H > 0);
    const int imageRows =
        createBatchOutput(out, channels * size.height, size.width, batch, outImageRows);
    const int px = ocl::pixelVec(cv::ocl::Device::getDefault());  // pixels per work-item
    cv::ocl::Kernel k = ocl::getKernel("cnn", "cnn_resize", ocl::define("PXR", px));
    k.args(cv::ocl::KernelArg::ReadOnlyNoSize(in), H, in.cols,
           cv::ocl::KernelArg::WriteOnlyNoSize(out), size.height, size.width, channels, batch,
           imageRows);
    size_t global[3] = { size_t((size.width + px - 1) / px), size_t(size.height),
                         size_t(batch) * size_t(channels) };
    ocl::launch(k, "cnn_resize", 3, global);
}

}}}  // namespace cv::dt::cnn
