#include "volume_limits.hpp"

#include <climits>

#include <unistd.h>

namespace cv { namespace dt {

int64_t volumeBytes(Size size, int numDisparities)
{
    return int64_t(size.width) * size.height * numDisparities * int64_t(sizeof(float));
}

void checkVolumeRow(Size size, int numDisparities)
{
    const int kRowPad = 64;  // more than any tuning pads numDisparities by (ocl/tuning.hpp)
    const int64_t cells = int64_t(size.width) * (int64_t(numDisparities) + kRowPad);
    if (cells > INT_MAX)
        CV_Error(Error::StsOutOfRange,
                 cv::format("StereoDTMatcher::compute: a cost-volume row of %d pixels x %d "
                            "disparities (+%d padding) = %lld cells exceeds the limit of %d; "
                            "reduce numDisparities or the image width", size.width,
                            numDisparities, kRowPad, (long long)cells, INT_MAX));
}

void checkHostVolume(Size size, int numDisparities, int64_t memoryBytes)
{
    checkVolumeRow(size, numDisparities);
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
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGE_SIZE)
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && pageSize > 0) return int64_t(pages) * pageSize;
#endif
    return 0;
}

}}  // namespace cv::dt
