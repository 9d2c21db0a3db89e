#include "unshake/image/channels.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <vector>

namespace unshake {
namespace {

// Large enough (12 MB) that the bands run in parallel, and rows not a multiple of a band.
cv::Mat RandomImage(int type) {
  cv::Mat image(1001, 1003, type);
  cv::randu(image, cv::Scalar::all(-1), cv::Scalar::all(1));
  return image;
}

TEST(Channels, SplitAndMergeMatchOpenCvBitForBit) {
  for (int type : {CV_32FC3, CV_32FC1, CV_8UC3, CV_16UC4}) {
    const cv::Mat image = RandomImage(type);
    std::vector<cv::Mat> theirs;
    cv::split(image, theirs);
    const std::vector<cv::Mat> ours = SplitChannels(image);
    ASSERT_EQ(ours.size(), theirs.size());
    for (std::size_t c = 0; c < ours.size(); ++c) {
      EXPECT_EQ(cv::norm(ours[c], theirs[c], cv::NORM_INF), 0) << "type " << type << " c " << c;
    }
    const cv::Mat merged = MergeChannels(ours);
    ASSERT_EQ(merged.type(), image.type());
    EXPECT_EQ(cv::norm(merged, image, cv::NORM_INF), 0) << "type " << type;
  }
}

TEST(Channels, SplitOfARegionAndZeros) {
  const cv::Mat image = RandomImage(CV_32FC3);
  const cv::Mat region = image(cv::Rect(7, 5, 300, 200));  // not continuous
  std::vector<cv::Mat> theirs;
  cv::split(region, theirs);
  const std::vector<cv::Mat> ours = SplitChannels(region);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(cv::norm(ours[c], theirs[c], cv::NORM_INF), 0);
  const cv::Mat zeros = ZerosOnAllCores({2000, 1500}, CV_32F);
  EXPECT_EQ(zeros.size(), cv::Size(2000, 1500));
  EXPECT_EQ(cv::countNonZero(zeros), 0);
  EXPECT_THROW(MergeChannels({ours[0], ours[1](cv::Rect(0, 0, 10, 10))}), std::invalid_argument);
}

}  // namespace
}  // namespace unshake
