// SPDX-License-Identifier: Apache-2.0
#include "ocl/program.hpp"

#include "ocl/embedded_kernels.hpp"
#include "ocl/tuning.hpp"

#include <map>
#include <mutex>
#include <set>
#include <tuple>
#include <unordered_set>

namespace cv { namespace dt { namespace ocl {

namespace {

const cv::ocl::ProgramSource& programSource(const char* file)
{
    static std::mutex mutex;
    static std::map<std::string, cv::ocl::ProgramSource> sources;
    std::lock_guard<std::mutex> lock(mutex);
    auto it = sources.find(file);
    if (it != sources.end()) return it->second;
    for (const EmbeddedKernel& k : embeddedKernels())
        if (std::string(k.file) == file)
            return sources.emplace(file, cv::ocl::ProgramSource("opencv_dt", file, k.source, ""))
                .first->second;
    CV_Error(Error::StsInternal, cv::format("opencv_dt: no embedded OpenCL source cl/%s.cl", file));
}

thread_local KernelTimer* currentTimer = nullptr;

std::mutex builtMutex;
std::set<std::tuple<const void*, std::string, std::string>>
    builtPrograms;  // context, file, options

// Counts the first request of (context, file, options); a context freed and replaced at the
// same address may count too few, never too many. getKernel runs per launch: each thread first
// looks the key's hash up in its own set, without the lock or a copy of the strings.
void countProgram(const char* file, const std::string& options)
{
    const void* context = cv::ocl::Context::getDefault().ptr();
    const size_t key = std::hash<const void*>()(context) ^
                       (std::hash<std::string>()(file) * 31u + std::hash<std::string>()(options));
    thread_local std::unordered_set<size_t> seen;
    if (!seen.insert(key).second) return;
    std::lock_guard<std::mutex> lock(builtMutex);
    builtPrograms.emplace(context, file, options);
}

}  // namespace

KernelTimer::KernelTimer() : previous_(currentTimer)
{
    currentTimer = this;
}
KernelTimer::~KernelTimer()
{
    currentTimer = previous_;
}

double KernelTimer::take()
{
    const double ms = double(ns_) * 1e-6;
    ns_ = 0;
    return ms;
}

int programsBuilt()
{
    std::lock_guard<std::mutex> lock(builtMutex);
    return int(builtPrograms.size());
}

cv::ocl::Kernel getKernel(const char* file, const char* name, const std::string& options)
{
    countProgram(file, options);
    cv::ocl::Kernel k(name, programSource(file), options);
    if (k.empty())
        CV_Error(Error::OpenCLApiCallError,
                 cv::format("opencv_dt: cannot build kernel '%s' of cl/%s.cl with options '%s' for "
                            "device '%s' (the OpenCL build log is printed above)",
                            name, file, options.c_str(),
                            cv::ocl::Device::getDefault().name().c_str()));
    return k;
}

void launch(cv::ocl::Kernel& k, const char* name, int dims, const size_t* global,
            const size_t* local)
{
    size_t g[3] = { 1, 1, 1 }, l[3] = { 1, 1, 1 };
    for (int i = 0; i < dims; ++i)
    {
        g[i] = global[i];
        if (local) l[i] = local[i];
    }
    if (g[0] * g[1] * g[2] == 0) return;  // nothing to do (cannot happen for validated sizes)
    if (!local)
    {
        // The device's work-group width for kernels that leave it open (ocl/tuning.hpp): the
        // first dimension rounded up to it (every such kernel checks its bounds).
        const cv::ocl::Device& dev = cv::ocl::Device::getDefault();
        thread_local const void* tunedFor = nullptr;
        thread_local int width = 0;
        if (dev.ptr() != tunedFor)
        {
            width = fusedTuning(dev, 1).localWidth;
            tunedFor = dev.ptr();
        }
        if (width > 0)
        {
            g[0] = (g[0] + size_t(width) - 1) / size_t(width) * size_t(width);
            l[0] = size_t(width);
            local = l;
        }
    }
    if (KernelTimer* timer = currentTimer)
    {
        // Finishes the default queue first, so the order of the stream is kept.
        const int64 ns = k.runProfiling(dims, g, local ? l : nullptr);
        if (ns < 0)
            CV_Error(Error::OpenCLApiCallError,
                     cv::format("opencv_dt: launching kernel '%s' over %zux%zux%zu work-items with "
                                "profiling failed",
                                name, g[0], g[1], g[2]));
        timer->ns_ += ns;
        ++timer->kernels_;
        return;
    }
    if (!k.run(dims, g, local ? l : nullptr, false))
        CV_Error(Error::OpenCLApiCallError,
                 cv::format("opencv_dt: launching kernel '%s' over %zux%zux%zu work-items failed",
                            name, g[0], g[1], g[2]));
}

std::string define(const char* name, int value)
{
    return cv::format(" -D %s=%d", name, value);
}

}}}  // namespace cv::dt::ocl
