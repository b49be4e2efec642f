// SPDX-License-Identifier: Apache-2.0
// Counters for the video tests (tests/test_video.cpp, opencv_context/): buffers allocated on the
// host and on the device, and programs built, between two points of a test.
#ifndef OPENCV_DT_TEST_VIDEO_CHECKS_HPP
#define OPENCV_DT_TEST_VIDEO_CHECKS_HPP

#include <opencv2/core.hpp>
#include <opencv2/core/utils/allocator_stats.hpp>

#include <atomic>

namespace cv { namespace ocl {
// OpenCV's OpenCL allocator counts every UMat buffer it hands out (from its pool or new); the
// function is exported by libopencv_core 4.x (core/src/ocl.cpp) but declared in no header.
CV_EXPORTS cv::utils::AllocatorStatisticsInterface& getOpenCLAllocatorStatistics();
}}  // namespace cv::ocl

namespace dttest {

/** Counts the host Mats (and host UMats) allocated while it is OpenCV's default allocator. */
class CountingAllocator : public cv::MatAllocator
{
public:
    CountingAllocator() : base_(cv::Mat::getDefaultAllocator())
    {
        cv::Mat::setDefaultAllocator(this);
    }
    ~CountingAllocator() override { cv::Mat::setDefaultAllocator(base_); }

    cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                           cv::AccessFlag flags, cv::UMatUsageFlags usage) const override
    {
        ++count;
        return base_->allocate(dims, sizes, type, data, step, flags, usage);
    }
    bool allocate(cv::UMatData* u, cv::AccessFlag flags, cv::UMatUsageFlags usage) const override
    {
        return base_->allocate(u, flags, usage);
    }
    void deallocate(cv::UMatData* u) const override { base_->deallocate(u); }

    mutable std::atomic<int> count{ 0 };

private:
    cv::MatAllocator* base_;
};

inline uint64_t deviceAllocations()
{
    return cv::ocl::getOpenCLAllocatorStatistics().getNumberOfAllocations();
}

}  // namespace dttest

#endif
