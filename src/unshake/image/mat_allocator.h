// Large cv::Mat buffers on transparent huge pages (FftMalloc): a 12 MP float photo is 144 MB,
// and a fresh process faults in every 4 KB page of each new image (~50,000 faults at 1080p,
// ~200,000 at 12 MP; measured in docs/benchmarks.md, "Session 3 speed").
#pragma once

namespace unshake {

// Makes OpenCV allocate every later cv::Mat through FftMalloc. Call once, first thing in
// main(); Mats allocated before keep their own allocator, so it is safe at any time.
void UseHugePageMatAllocator();

}  // namespace unshake
