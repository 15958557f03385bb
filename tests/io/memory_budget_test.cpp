// SPDX-License-Identifier: Apache-2.0
// The memory budget: byte sizes, the machine's memory from /proc/meminfo and a cgroup limit,
// and the refusal of a need above the budget.
#include <gtest/gtest.h>

#include "irnuc/error.hpp"
#include "irnuc/memory_budget.hpp"

namespace irnuc {
namespace {

TEST(MemoryBudget, ByteSizes) {
  EXPECT_EQ(parse_byte_size("4G"), 4ull << 30);
  EXPECT_EQ(parse_byte_size("512M"), 512ull << 20);
  EXPECT_EQ(parse_byte_size("1.5GiB"), 3ull << 29);
  EXPECT_EQ(parse_byte_size("300kB"), 300ull << 10);
  EXPECT_EQ(parse_byte_size("1000000"), 1000000u);
  EXPECT_EQ(parse_byte_size("auto"), 0u);
  for (const char* bad : {"", "lots", "-1G", "4X", "nanG", "0", "1e30G"})
    EXPECT_THROW(parse_byte_size(bad), InvalidArgument) << bad;
}

TEST(MemoryBudget, MachineMemoryIsTheSmallerOfMemAvailableAndTheCgroupHeadroom) {
  const std::string meminfo = "MemTotal: 24000000 kB\nMemFree: 100 kB\nMemAvailable: 6000000 kB\n";
  MachineMemory m = machine_memory_from(meminfo, "", "", "", "");
  EXPECT_EQ(m.bytes, 6000000ull * 1024);
  EXPECT_EQ(m.source, "MemAvailable");
  // A 2 GiB limit with 1.5 GiB used, 1 GiB of it inactive file cache: 1.5 GiB of headroom.
  m = machine_memory_from(meminfo, "2147483648\n", "1610612736\n",
                          "anon 5\ninactive_file 1073741824\nactive_file 3\n", "memory.max");
  EXPECT_EQ(m.bytes, 1610612736u);
  EXPECT_EQ(m.source, "the headroom under the cgroup's memory.max");
  // No limit ("max", or v1's 2^63 - page): MemAvailable rules.
  EXPECT_EQ(machine_memory_from(meminfo, "max\n", "5\n", "", "memory.max").source, "MemAvailable");
  EXPECT_EQ(machine_memory_from(meminfo, "9223372036854771712\n", "5\n", "", "l").source,
            "MemAvailable");
}

TEST(MemoryBudget, ANeedAboveTheBudgetIsRefusedNamingItsParts) {
  MemoryNeed need;
  need.add("method kalman", 700'000'000);
  need.add("reader", 30'000'000);
  EXPECT_NO_THROW(check_memory_budget(need, 1ull << 30, "x.png", 4096, 4096));
  try {
    check_memory_budget(need, 100ull << 20, "x.png", 4096, 4096);
    FAIL() << "accepted";
  } catch (const DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("x.png: 4096x4096 frames need 730 MB for this run (method kalman 700 MB, "
                     "reader 30 MB), above the memory budget of 105 MB (as set)"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("--max-memory 1G"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace irnuc
