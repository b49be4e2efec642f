// SPDX-License-Identifier: Apache-2.0
// opencv_dt_list_devices: the OpenCL platforms and devices OpenCV's runtime loader finds (the
// same loading the matcher uses), one line each. Exit status 1 when there is none: the probe
// gpu_bench.sh runs before the benchmarks on a lent machine.
#include <opencv2/core.hpp>
#include <opencv2/core/ocl.hpp>

#include <cstdlib>
#include <iostream>
#include <vector>

int main()
{
    std::vector<cv::ocl::PlatformInfo> platforms;
    cv::ocl::getPlatfomsInfo(platforms);  // sic: OpenCV's spelling
    int devices = 0;
    for (const cv::ocl::PlatformInfo& p : platforms)
    {
        std::cout << "platform: " << p.name() << " (" << p.vendor() << ", " << p.version() << ")\n";
        for (int i = 0; i < p.deviceNumber(); ++i)
        {
            cv::ocl::Device d;
            p.getDevice(d, i);
            std::cout << "  device: " << d.name() << " ["
                      << (d.type() & cv::ocl::Device::TYPE_GPU ? "GPU" : "CPU or other") << ", "
                      << d.version() << ", " << d.maxComputeUnits() << " compute units, "
                      << (d.globalMemSize() >> 20) << " MiB]\n";
            ++devices;
        }
    }
    if (devices == 0)
    {
        std::cerr << "opencv_dt_list_devices: no OpenCL device (OPENCV_OPENCL_RUNTIME="
                  << (std::getenv("OPENCV_OPENCL_RUNTIME") ? std::getenv("OPENCV_OPENCL_RUNTIME")
                                                           : "unset")
                  << ")\n";
        return 1;
    }
    return 0;
}
