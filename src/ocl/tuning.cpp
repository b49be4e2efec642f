// SPDX-License-Identifier: Apache-2.0
#include "ocl/tuning.hpp"

#include "ocl/program.hpp"

#include <cstdlib>
#include <sstream>

namespace cv { namespace dt { namespace ocl {

namespace {

int nextPow2(int v)
{
    int p = 1;
    while (p < v) p *= 2;
    return p;
}

// "vec=8,lwsk=1,half=1" -> fields of `t`.
void applyOverride(const char* text, FusedTuning& t)
{
    // key -> setter of the field it overrides
    struct Field
    {
        const char* key;
        void (*set)(FusedTuning&, long);
    };
    static const Field fields[] = {
        { "vec", [](FusedTuning& f, long v) { f.vec = int(v); } },
        { "lwsk", [](FusedTuning& f, long v) { f.lwsK = int(v); } },
        { "half", [](FusedTuning& f, long v) { f.halfStorage = v != 0; } },
        { "pixvec", [](FusedTuning& f, long v) { f.pixelVec = int(v); } },
        { "local", [](FusedTuning& f, long v) { f.columnLocal = v != 0; } },
        { "lws", [](FusedTuning& f, long v) { f.localWidth = int(v); } },
        { "prefetch", [](FusedTuning& f, long v) { f.prefetchRows = int(v); } },
        { "hconv", [](FusedTuning& f, long v) { f.halfConvert = v != 0; } },
        { "wide", [](FusedTuning& f, long v) { f.wideCost = v != 0; } },
        { "vpopcnt", [](FusedTuning& f, long v) { f.vpopcntw = v != 0; } },
    };
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ','))
    {
        const size_t eq = item.find('=');
        const std::string key = item.substr(0, eq);
        char* end = nullptr;
        const long v = eq == std::string::npos ? 0 : std::strtol(item.c_str() + eq + 1, &end, 10);
        const Field* field = nullptr;
        for (const Field& f : fields)
            if (key == f.key) field = &f;
        if (eq == std::string::npos || end == item.c_str() + eq + 1 || *end != '\0' || !field)
            CV_Error(Error::StsBadArg,
                     cv::format("OPENCV_DT_FUSED_TUNING: cannot read '%s' in '%s'; expected "
                                "comma-separated vec=N, lwsk=N, half=0|1, pixvec=N, local=0|1, "
                                "lws=N, prefetch=N, hconv=0|1, wide=0|1, vpopcnt=0|1",
                                item.c_str(), text));
        field->set(t, v);
    }
}

}  // namespace

bool hostHasBitalg()
{
#if defined(__x86_64__) && defined(__GNUC__)
    return __builtin_cpu_supports("avx512bitalg") && __builtin_cpu_supports("avx512bw");
#else
    return false;
#endif
}

FusedTuning fusedTuning(const cv::ocl::Device& dev, int numDisparities)
{
    FusedTuning t;
    if (dev.type() & cv::ocl::Device::TYPE_CPU)
    {
        t.vec = dev.preferredVectorWidthFloat() >= 16 ? 16 : 8;
        t.lwsK = 1;
        t.pixelVec = t.vec;
        t.columnLocal = true;
        t.localWidth = 16;
        t.prefetchRows = 16;
        t.halfConvert = true;
        t.wideCost = true;
        t.vpopcntw = hostHasBitalg();  // a CPU device runs on the host
    }
    else
    {
        t.vec = 1;
        t.lwsK = std::min(64, nextPow2(numDisparities));
    }
    if (const char* env = std::getenv("OPENCV_DT_FUSED_TUNING"))
        if (*env) applyOverride(env, t);
    checkTuning(t);
    return t;
}

int pixelVec(const cv::ocl::Device& dev)
{
    return fusedTuning(dev, 1).pixelVec;  // does not depend on the range
}

void checkTuning(const FusedTuning& t)
{
    for (int v : { t.vec, t.pixelVec })
        if (v != 1 && v != 2 && v != 4 && v != 8 && v != 16)
            CV_Error(Error::StsOutOfRange,
                     cv::format("opencv_dt: kernel vector width %d (vec %d, pixvec %d); expected "
                                "1, 2, 4, 8 or 16",
                                v, t.vec, t.pixelVec));
    if (t.prefetchRows < 0 || t.prefetchRows > 1024)
        CV_Error(Error::StsOutOfRange,
                 cv::format("opencv_dt: prefetch distance %d rows; expected 0 (none) to 1024",
                            t.prefetchRows));
    if (t.localWidth < 0 || t.localWidth > 1024)
        CV_Error(Error::StsOutOfRange,
                 cv::format("opencv_dt: work-group width %d; expected 0 (the driver's choice) to "
                            "1024",
                            t.localWidth));
    if (t.vpopcntw && !hostHasBitalg())
        CV_Error(Error::StsNotImplemented,
                 "opencv_dt: the vpopcntw cost path needs a CPU with AVX512_BITALG, which this "
                 "host lacks; expected vpopcnt=0");
    if (t.lwsK < 1 || t.lwsK > 256 || (t.lwsK & (t.lwsK - 1)) != 0)
        CV_Error(Error::StsOutOfRange,
                 cv::format("opencv_dt: fused-kernel work-group size %d; expected a power of two "
                            "in 1..256",
                            t.lwsK));
}

int paddedDisparities(const FusedTuning& t, int numDisparities)
{
    return (numDisparities + t.vec - 1) / t.vec * t.vec;
}

size_t columnBytes(const FusedTuning& t, int rows, int numDisparities)
{
    return size_t(rows) * size_t(paddedDisparities(t, numDisparities)) * sizeof(float);
}

bool columnInLocal(const FusedTuning& t, const cv::ocl::Device& dev, int rows, int numDisparities)
{
    const size_t padded = size_t(paddedDisparities(t, numDisparities));
    // dt_vertical_wta's own local arrays (LWS_K > 1): a row of costs and the reduction
    const size_t own = t.lwsK > 1 ? padded * 4 + size_t(t.lwsK) * 8 : 0;
    return t.columnLocal && columnBytes(t, rows, numDisparities) + own <= dev.localMemSize();
}

bool pipelinedColumns(const FusedTuning& t, const cv::ocl::Device& dev, int rows,
                      int numDisparities)
{
    return t.lwsK == 1 && columnInLocal(t, dev, rows, numDisparities) &&
           2 * columnBytes(t, rows, numDisparities) <= dev.localMemSize();
}

int packVec(const FusedTuning& t)
{
    return t.pixelVec == 16 ? 16 : 1;
}

std::string tuningOptions(const FusedTuning& t, int numDisparities, bool columnLocal)
{
    return define("NUM_DISP", numDisparities) + define("VEC", t.vec) + define("LWS_K", t.lwsK) +
           define("HALF_STORAGE", t.halfStorage ? 1 : 0) +
           define("COLUMN_LOCAL", columnLocal ? 1 : 0) + define("PREFETCH_ROWS", t.prefetchRows) +
           define("HALF_CONVERT", t.halfConvert ? 1 : 0) + define("WIDE_COST", t.wideCost ? 1 : 0) +
           define("VPOPCNTW", t.vpopcntw ? 1 : 0) + define("PACK_VEC", packVec(t));
}

}}}  // namespace cv::dt::ocl
