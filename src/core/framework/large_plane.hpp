// SPDX-License-Identifier: Apache-2.0
// Internal: large zero-filled buffers backed by huge pages where the system offers them.
#pragma once

#include <cstddef>
#include <vector>

namespace irnuc::detail {

/// Asks the kernel to back the whole 2 MiB pages inside [p, p + bytes) with transparent huge
/// pages when they are first touched (Linux madvise(MADV_HUGEPAGE); a no-op elsewhere, for
/// buffers under 4 MiB, or when the system refuses). The memory's contents are unchanged.
/// O(1).
void advise_huge_pages(void* p, std::size_t bytes) noexcept;

/// v.assign(n, T{}), the same values, with the buffer advised for huge pages before it is first
/// written: a buffer of tens of MiB then takes one page fault per 2 MiB instead of one per 4
/// KiB, which on a virtual machine is most of the cost of setting it up. A buffer that already
/// holds n elements' capacity is reused as it is. O(n).
template <class T>
void assign_zeros_large(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.assign(n, T{});
}

}  // namespace irnuc::detail
