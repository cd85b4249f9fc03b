// The CPUs this process may use: the affinity mask, capped by the cgroup CPU quota (a
// container's `--cpus`), which std::thread::hardware_concurrency() ignores. `workers = 0` and
// `threads_per_job = 0` mean this many.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace rotordem::server {

// cgroup v2 `cpu.max` ("QUOTA PERIOD", QUOTA "max" = no limit): QUOTA / PERIOD CPUs, or nullopt
// when unlimited or unreadable.
std::optional<double> parse_cgroup_v2_cpu_max(std::string_view text);

// cgroup v1 `cpu.cfs_quota_us` and `cpu.cfs_period_us` (quota -1 = no limit): quota / period
// CPUs, or nullopt.
std::optional<double> parse_cgroup_v1_cfs(std::string_view quota, std::string_view period);

// This process's cgroup v2 path from /proc/self/cgroup ("0::/PATH"), or nullopt (v1 only).
std::optional<std::string> parse_cgroup_v2_path(std::string_view proc_self_cgroup);

// CPUs available: min(affinity mask, ceil(cgroup quota)), at least 1. `cgroup_root` is where the
// cgroup file systems are mounted (/sys/fs/cgroup; tests point it elsewhere).
int available_cpus(const std::string& cgroup_root = "/sys/fs/cgroup",
                   const std::string& proc_self_cgroup = "/proc/self/cgroup");

}  // namespace rotordem::server
