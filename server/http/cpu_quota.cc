#include "server/http/cpu_quota.h"

#include <sched.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

namespace rotordem::server {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())) != 0) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0) s.remove_suffix(1);
  return s;
}

std::optional<long long> parse_integer(std::string_view text) {
  text = trim(text);
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::optional<double> quota_ratio(long long quota, long long period) {
  if (quota <= 0 || period <= 0) return std::nullopt;
  return static_cast<double>(quota) / static_cast<double>(period);
}

int affinity_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace

std::optional<double> parse_cgroup_v2_cpu_max(std::string_view text) {
  text = trim(text);
  const auto space = text.find(' ');
  if (space == std::string_view::npos) return std::nullopt;
  const std::string_view quota = trim(text.substr(0, space));
  if (quota == "max") return std::nullopt;
  const auto q = parse_integer(quota);
  const auto p = parse_integer(text.substr(space + 1));
  if (!q || !p) return std::nullopt;
  return quota_ratio(*q, *p);
}

std::optional<double> parse_cgroup_v1_cfs(std::string_view quota, std::string_view period) {
  const auto q = parse_integer(quota);
  const auto p = parse_integer(period);
  if (!q || !p) return std::nullopt;
  return quota_ratio(*q, *p);
}

std::optional<std::string> parse_cgroup_v2_path(std::string_view text) {
  while (!text.empty()) {
    const auto end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    if (line.starts_with("0::")) return std::string(trim(line.substr(3)));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return std::nullopt;
}

int available_cpus(const std::string& cgroup_root, const std::string& proc_self_cgroup) {
  const int cpus = affinity_cpus();
  std::optional<double> quota;
  // v2: the process's own cgroup (and its parents, nearest first), then the root.
  if (const auto self = read_file(proc_self_cgroup)) {
    if (auto path = parse_cgroup_v2_path(*self)) {
      while (!quota) {
        if (const auto text = read_file(cgroup_root + *path + (path->ends_with('/') ? "" : "/") +
                                        "cpu.max")) {
          quota = parse_cgroup_v2_cpu_max(*text);
          if (quota) break;
        }
        if (path->empty() || *path == "/") break;
        const auto slash = path->find_last_of('/');
        *path = slash == std::string::npos || slash == 0 ? "/" : path->substr(0, slash);
      }
    }
  }
  // v1: the cpu controller's quota (mounted as cpu,cpuacct or cpu).
  for (const char* dir : {"/cpu,cpuacct/", "/cpu/"}) {
    if (quota) break;
    const auto q = read_file(cgroup_root + dir + "cpu.cfs_quota_us");
    const auto p = read_file(cgroup_root + dir + "cpu.cfs_period_us");
    if (q && p) quota = parse_cgroup_v1_cfs(*q, *p);
  }
  if (!quota) return cpus;
  return std::clamp(static_cast<int>(std::ceil(*quota - 1e-9)), 1, cpus);
}

}  // namespace rotordem::server
