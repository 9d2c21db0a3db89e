#include "unshake/image/mat_allocator.h"

#include <opencv2/core.hpp>

#include "unshake/image/fft.h"

namespace unshake {

namespace {

// OpenCV's StdMatAllocator (modules/core/src/matrix.cpp) with FftMalloc for the memory.
class HugePageMatAllocator : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data0, size_t* step,
                         cv::AccessFlag, cv::UMatUsageFlags) const override {
    size_t total = CV_ELEM_SIZE(type);
    for (int i = dims - 1; i >= 0; i--) {
      if (step) {
        if (data0 && step[i] != cv::Mat::AUTO_STEP) {
          CV_Assert(total <= step[i]);
          total = step[i];
        } else {
          step[i] = total;
        }
      }
      total *= sizes[i];
    }
    auto* data = static_cast<uchar*>(data0 ? data0 : FftMalloc(total));
    auto* u = new cv::UMatData(this);
    u->data = u->origdata = data;
    u->size = total;
    if (data0) u->flags |= cv::UMatData::USER_ALLOCATED;
    return u;
  }

  bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override {
    return u != nullptr;
  }

  void deallocate(cv::UMatData* u) const override {
    if (u == nullptr) return;
    CV_Assert(u->urefcount == 0 && u->refcount == 0);
    if (!(u->flags & cv::UMatData::USER_ALLOCATED)) FftFree(u->origdata);
    delete u;
  }
};

}  // namespace

void UseHugePageMatAllocator() {
  static HugePageMatAllocator* allocator = new HugePageMatAllocator;  // outlives every Mat
  cv::Mat::setDefaultAllocator(allocator);
}

}  // namespace unshake
