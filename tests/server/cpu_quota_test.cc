// The cgroup CPU quota behind `workers = 0` (server/http/cpu_quota.h): the parsers on sample
// contents of cpu.max (v2) and cpu.cfs_quota_us / cpu.cfs_period_us (v1), and available_cpus()
// on a fake cgroup tree.
#include "server/http/cpu_quota.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

namespace rotordem::server {
namespace {

namespace fs = std::filesystem;

TEST(CgroupV2CpuMax, Parses) {
  EXPECT_EQ(parse_cgroup_v2_cpu_max("max 100000\n"), std::nullopt);
  EXPECT_DOUBLE_EQ(*parse_cgroup_v2_cpu_max("150000 100000\n"), 1.5);
  EXPECT_DOUBLE_EQ(*parse_cgroup_v2_cpu_max("200000 100000"), 2.0);
  EXPECT_DOUBLE_EQ(*parse_cgroup_v2_cpu_max("50000 100000\n"), 0.5);
  EXPECT_EQ(parse_cgroup_v2_cpu_max(""), std::nullopt);
  EXPECT_EQ(parse_cgroup_v2_cpu_max("garbage"), std::nullopt);
  EXPECT_EQ(parse_cgroup_v2_cpu_max("100000 0"), std::nullopt);
  EXPECT_EQ(parse_cgroup_v2_cpu_max("-1 100000"), std::nullopt);
}

TEST(CgroupV1Cfs, Parses) {
  EXPECT_EQ(parse_cgroup_v1_cfs("-1\n", "100000\n"), std::nullopt);
  EXPECT_DOUBLE_EQ(*parse_cgroup_v1_cfs("300000\n", "100000\n"), 3.0);
  EXPECT_DOUBLE_EQ(*parse_cgroup_v1_cfs("25000", "100000"), 0.25);
  EXPECT_EQ(parse_cgroup_v1_cfs("x", "100000"), std::nullopt);
}

TEST(CgroupV2Path, FromProcSelfCgroup) {
  EXPECT_EQ(*parse_cgroup_v2_path("0::/\n"), "/");
  EXPECT_EQ(*parse_cgroup_v2_path("12:cpu,cpuacct:/docker/abc\n0::/system.slice/x.service\n"),
            "/system.slice/x.service");
  EXPECT_EQ(parse_cgroup_v2_path("4:memory:/a\n1:cpu:/\n"), std::nullopt);
}

class FakeCgroup : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("rotordem-cgroup-test-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  void write(const fs::path& relative, const std::string& text) {
    fs::create_directories((root_ / relative).parent_path());
    std::ofstream(root_ / relative) << text;
  }
  int cpus() { return available_cpus((root_ / "sys").string(), (root_ / "self").string()); }
  static int host() {
    return available_cpus("/nonexistent-cgroup-root", "/nonexistent-proc-self-cgroup");
  }
  fs::path root_;
};

TEST_F(FakeCgroup, NoQuotaIsEveryCpu) {
  write("self", "0::/\n");
  write("sys/cpu.max", "max 100000\n");
  EXPECT_EQ(cpus(), host());
  EXPECT_GE(host(), 1);
}

TEST_F(FakeCgroup, V2QuotaOfTheOwnCgroupRoundsUp) {
  write("self", "0::/kubepods/pod1\n");
  write("sys/kubepods/pod1/cpu.max", "50000 100000\n");  // half a CPU: one worker
  EXPECT_EQ(cpus(), 1);
}

TEST_F(FakeCgroup, V2QuotaOfAParent) {
  write("self", "0::/a/b\n");
  write("sys/a/b/cpu.max", "max 100000\n");
  write("sys/a/cpu.max", "100000 100000\n");
  EXPECT_EQ(cpus(), 1);
}

TEST_F(FakeCgroup, V1Quota) {
  write("self", "2:cpu,cpuacct:/\n");
  write("sys/cpu,cpuacct/cpu.cfs_quota_us", "100000\n");
  write("sys/cpu,cpuacct/cpu.cfs_period_us", "100000\n");
  EXPECT_EQ(cpus(), 1);
  write("sys/cpu,cpuacct/cpu.cfs_quota_us", "-1\n");
  EXPECT_EQ(cpus(), host());
}

TEST_F(FakeCgroup, QuotaAboveTheCpusIsTheCpus) {
  write("self", "0::/\n");
  write("sys/cpu.max", "100000000 100000\n");  // 1000 CPUs
  EXPECT_EQ(cpus(), host());
}

}  // namespace
}  // namespace rotordem::server
