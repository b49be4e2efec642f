// SPDX-License-Identifier: Apache-2.0
#include "ocl/device.hpp"

#include "opencv_dt/stereo_dt_matcher.hpp"

#include <mutex>
#include <vector>

namespace cv { namespace dt { namespace ocl {

namespace {

// Our own execution context on the first GPU, else the first CPU device, of any platform.
// Created once: building a context and its programs is far too slow to repeat per frame.
const cv::ocl::OpenCLExecutionContext& ownContext()
{
    static std::once_flag once;
    static cv::ocl::OpenCLExecutionContext ctx;
    std::call_once(once, [] {
        if (!cv::ocl::haveOpenCL()) return;
        std::vector<cv::ocl::PlatformInfo> platforms;
        try
        {
            cv::ocl::getPlatfomsInfo(platforms);
        }
        catch (const cv::Exception&)
        {
            return;
        }
        for (int wanted : { cv::ocl::Device::TYPE_GPU, cv::ocl::Device::TYPE_ACCELERATOR,
                            cv::ocl::Device::TYPE_CPU })
            for (const cv::ocl::PlatformInfo& p : platforms)
                for (int i = 0; i < p.deviceNumber(); ++i)
                {
                    cv::ocl::Device dev;
                    p.getDevice(dev, i);
                    if (!(dev.type() & wanted) || !dev.available() || !dev.compilerAvailable())
                        continue;
                    try
                    {
                        cv::ocl::Context c = cv::ocl::Context::fromDevice(dev);
                        if (c.ptr() == nullptr) continue;
                        ctx = cv::ocl::OpenCLExecutionContext::create(c, c.device(0));
                        return;
                    }
                    catch (const cv::Exception&)
                    { /* try the next device */
                    }
                }
    });
    return ctx;
}

// True when OpenCV itself has a usable default device: then useOpenCL() == false means the
// caller switched OpenCL off.
bool opencvHasDevice()
{
    if (!cv::ocl::haveOpenCL()) return false;
    try
    {
        const cv::ocl::Device& d = cv::ocl::Device::getDefault();
        return d.ptr() != nullptr && d.available();
    }
    catch (const cv::Exception&)
    {
        return false;
    }
}

// EXEC_OPENCL never falls back to the reference path: the reason it would is the error.
void refuseReference(int mode, const char* why)
{
    if (mode == StereoDTMatcher::EXEC_OPENCL)
        CV_Error(Error::OpenCLInitError,
                 std::string("StereoDTMatcher: execution mode EXEC_OPENCL, but ") + why);
}

std::string describe(const char* where, const cv::ocl::Device& d)
{
    return cv::format("OpenCL (%s): %s [%s, %s]", where, d.name().c_str(), d.vendorName().c_str(),
                      d.version().c_str());
}

}  // namespace

Target selectTarget(int mode)
{
    Target t;
    if (mode == StereoDTMatcher::EXEC_REFERENCE)
    {
        t.info = "C++ reference (requested by setExecutionMode)";
        return t;
    }
    if (cv::ocl::useOpenCL())
    {
        t.kind = Target::OPENCV_CONTEXT;
        t.info = describe("OpenCV context", cv::ocl::Device::getDefault());
        return t;
    }
    if (opencvHasDevice())
    {
        refuseReference(mode, "OpenCL is disabled in OpenCV (cv::ocl::setUseOpenCL(false)); "
                              "enable it or use EXEC_AUTO");
        t.info = "C++ reference (OpenCL disabled by cv::ocl::setUseOpenCL(false))";
        return t;
    }
    const cv::ocl::OpenCLExecutionContext& own = ownContext();
    if (!own.empty())
    {
        t.kind = Target::OWN_CONTEXT;
        t.own = own;
        t.info = describe("own context", own.getDevice());
        return t;
    }
    refuseReference(mode, "no OpenCL device was found (install a GPU driver's OpenCL ICD or "
                          "PoCL, e.g. Debian's pocl-opencl-icd)");
    t.info = "C++ reference (no OpenCL device found)";
    return t;
}

TargetScope::TargetScope(const Target& target)
{
    if (target.kind != Target::OWN_CONTEXT) return;
    callerUseOpenCL_ = cv::ocl::useOpenCL();
    previous_ = cv::ocl::OpenCLExecutionContext::getCurrentRef();
    target.own.bind();
    bound_ = true;
}

TargetScope::~TargetScope()
{
    if (!bound_) return;
    // Finish our queue so that no work of ours is pending in a context the caller doesn't know.
    cv::ocl::Queue::getDefault().finish();
    if (!previous_.empty())
        previous_.bind();
    else
        cv::ocl::OpenCLExecutionContext::getCurrentRef() = cv::ocl::OpenCLExecutionContext();
    // bind() switches cv::ocl::useOpenCL() on for this thread: give the caller its flag back.
    cv::ocl::setUseOpenCL(callerUseOpenCL_);
}

}}}  // namespace cv::dt::ocl
