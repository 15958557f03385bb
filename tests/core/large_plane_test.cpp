// SPDX-License-Identifier: Apache-2.0
// Large zero-filled buffers: the values of v.assign(n, 0) with or without huge-page advice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

#include "framework/large_plane.hpp"

namespace irnuc::detail {
namespace {

TEST(LargePlane, AFreshBufferHoldsNZeros) {
  // 24 MiB: several whole 2 MiB pages inside, whatever the allocator's alignment.
  const std::size_t n = std::size_t{6} << 20;
  std::vector<float> v;
  assign_zeros_large(v, n);
  ASSERT_EQ(v.size(), n);
  EXPECT_TRUE(std::all_of(v.begin(), v.end(), [](float x) { return x == 0.0f; }));
}

TEST(LargePlane, ABufferThatHoldsDataIsZeroedInPlace) {
  const std::size_t n = std::size_t{3} << 20;
  std::vector<double> v(n + 100);
  std::iota(v.begin(), v.end(), 1.0);
  const double* before = v.data();
  assign_zeros_large(v, n);
  ASSERT_EQ(v.size(), n);
  EXPECT_EQ(v.data(), before);  // the capacity was enough: no new allocation
  EXPECT_TRUE(std::all_of(v.begin(), v.end(), [](double x) { return x == 0.0; }));
}

TEST(LargePlane, AGrowingBufferIsReallocatedAndZeroed) {
  std::vector<float> v(1000, 7.0f);
  const std::size_t n = std::size_t{5} << 20;
  assign_zeros_large(v, n);
  ASSERT_EQ(v.size(), n);
  EXPECT_TRUE(std::all_of(v.begin(), v.end(), [](float x) { return x == 0.0f; }));
}

TEST(LargePlane, AdviceLeavesWrittenContentsAlone) {
  std::vector<float> v(std::size_t{4} << 20);
  std::iota(v.begin(), v.end(), 0.0f);
  advise_huge_pages(v.data(), v.size() * sizeof(float));
  advise_huge_pages(nullptr, 1 << 30);   // no buffer: nothing to do
  advise_huge_pages(v.data() + 1, 100);  // under two huge pages: nothing to do
  for (std::size_t i = 0; i < v.size(); i += 4093) ASSERT_EQ(v[i], static_cast<float>(i));
}

}  // namespace
}  // namespace irnuc::detail
