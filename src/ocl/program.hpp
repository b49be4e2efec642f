// SPDX-License-Identifier: Apache-2.0
// Building kernels from the embedded sources and launching them with every call checked.
// Programs are cached by OpenCV per context, source and option string, so a kernel is
// compiled once per device and option set however often it is requested.
#ifndef OPENCV_DT_OCL_PROGRAM_HPP
#define OPENCV_DT_OCL_PROGRAM_HPP

#include <opencv2/core/ocl.hpp>

#include <cstdint>
#include <string>

namespace cv { namespace dt { namespace ocl {

/** The kernel `name` of cl/<file>.cl built with `options` for the current OpenCL context.
Throws cv::Exception naming the kernel and the options when it cannot be built. */
cv::ocl::Kernel getKernel(const char* file, const char* name, const std::string& options = "");

/** Enqueues `k` (no wait) over `global` work-items (dims 1..3, each rounded up to the
work-group size); throws cv::Exception naming the kernel when the launch fails. */
void launch(cv::ocl::Kernel& k, const char* name, int dims, const size_t* global,
            const size_t* local = nullptr);

/** Device time of the kernels this thread launches while the timer lives, from OpenCL
profiling events: launch() then finishes the queue, runs the kernel on the queue's profiling
twin (CL_QUEUE_PROFILING_ENABLE) and waits for it, adding CL_PROFILING_COMMAND_END - START.
That serialises the queue, so it is for profiling only; with no timer alive launch() just
enqueues (the fast path pays one thread-local read). Timers nest: the innermost one counts. */
class KernelTimer
{
public:
    KernelTimer();
    ~KernelTimer();
    KernelTimer(const KernelTimer&) = delete;
    KernelTimer& operator=(const KernelTimer&) = delete;

    /** Device milliseconds of the kernels since construction or the last take(); restarts. */
    double take();
    /** Kernels timed since construction. */
    int kernels() const { return kernels_; }

private:
    friend void launch(cv::ocl::Kernel&, const char*, int, const size_t*, const size_t*);
    KernelTimer* previous_;
    int64_t ns_ = 0;
    int kernels_ = 0;
};

/** k.args(a..., PtrWriteOnly(*out)) when `out` is set, else k.args(a...): for kernels whose
last parameter, an extra output, exists only under a -D option. */
template <class... A> void argsWithOptionalOutput(cv::ocl::Kernel& k, cv::UMat* out, const A&... a)
{
    if (out)
        k.args(a..., cv::ocl::KernelArg::PtrWriteOnly(*out));
    else
        k.args(a...);
}

/** Programs requested for the first time in a context, with their options, since the process
started: what OpenCV's program cache (unbounded by default) had to build. getKernel() counts
them. A test hook, kept in the library because the counter is its private state: tests check
that a matcher's second frame builds nothing. */
int programsBuilt();

/** `-D NAME=VALUE` for building. */
std::string define(const char* name, int value);

}}}  // namespace cv::dt::ocl

#endif
