// SPDX-License-Identifier: Apache-2.0
#include "volume_limits.hpp"

#if defined(_WIN32)
#ifndef NOMINMAX
#define NOMINMAX
#endif
#include <windows.h>
#elif defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace cv { namespace dt {

int64_t volumeBytes(Size size, int numDisparities)
{
    return int64_t(size.width) * size.height * numDisparities * int64_t(sizeof(float));
}

void checkHostVolume(Size size, int numDisparities, int64_t memoryBytes)
{
    const int64_t bytes = volumeBytes(size, numDisparities);
    if (memoryBytes > 0 && bytes > memoryBytes)
        CV_Error(Error::StsNoMem,
                 cv::format("StereoDTMatcher::compute: the cost volume (%dx%d pixels x %d "
                            "disparities x 4 bytes = %lld bytes) exceeds this machine's memory "
                            "(%lld bytes); reduce numDisparities or the image size",
                            size.width, size.height, numDisparities, (long long)bytes,
                            (long long)memoryBytes));
}

int64_t hostMemoryBytes()
{
#if defined(_WIN32)
    MEMORYSTATUSEX status;
    status.dwLength = sizeof(status);
    if (GlobalMemoryStatusEx(&status)) return int64_t(status.ullTotalPhys);
#elif defined(_SC_PHYS_PAGES) && defined(_SC_PAGE_SIZE)
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && pageSize > 0) return int64_t(pages) * pageSize;
#endif
    return 0;
}

}}  // namespace cv::dt
