// SPDX-License-Identifier: Apache-2.0
// Where compute() runs: OpenCV's OpenCL context, a context of our own, or the C++ reference.
#ifndef OPENCV_DT_OCL_DEVICE_HPP
#define OPENCV_DT_OCL_DEVICE_HPP

#include <opencv2/core/ocl.hpp>
#include <string>

namespace cv { namespace dt { namespace ocl {

struct Target
{
    enum Kind
    {
        REFERENCE,
        OPENCV_CONTEXT,
        OWN_CONTEXT
    };
    Kind kind = REFERENCE;
    cv::ocl::OpenCLExecutionContext own;  //!< set when kind == OWN_CONTEXT
    std::string info;                     //!< human-readable, for getDeviceInfo()
};

/** Chooses the target for `mode` (StereoDTMatcher::ExecutionMode). OpenCV's context when its
OpenCL is in use; our own (a GPU first, else a CPU device, created once per process) when OpenCV
has no device; the reference path when the caller disabled OpenCV's OpenCL or no device exists.
Throws for EXEC_OPENCL when no OpenCL device can be used. */
Target selectTarget(int mode);

/** Makes `target`'s context current for this thread while it lives, and restores both the
previous context and the caller's cv::ocl::useOpenCL() flag afterwards. */
class TargetScope
{
public:
    explicit TargetScope(const Target& target);
    ~TargetScope();
    TargetScope(const TargetScope&) = delete;
    TargetScope& operator=(const TargetScope&) = delete;

private:
    cv::ocl::OpenCLExecutionContext previous_;
    bool bound_ = false;
    bool callerUseOpenCL_ = false;
};

}}}  // namespace cv::dt::ocl

#endif
