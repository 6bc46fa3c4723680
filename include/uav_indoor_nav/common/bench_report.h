// Benchmark rows in the format of docs/CONTRACT.md "Benchmarks": every bench_<area> prints them
// as a table and writes them as a JSON list (`--out <file>`). Header-only, ROS-free.
#pragma once

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace uav_indoor_nav {

struct BenchRow {
  std::string stage, metric;
  double value;
  std::string unit, target;  // target: e.g. "<= 3"; empty or "info" when there is none
  bool pass;
};

/// The path after `--out` on the command line, or "" when there is none.
inline std::string benchOutPath(int argc, char** argv) {
  for (int i = 1; i + 1 < argc; ++i)
    if (!std::strcmp(argv[i], "--out")) return argv[i + 1];
  return "";
}

/// Prints the rows as an aligned table on stdout.
inline void printBenchRows(const std::vector<BenchRow>& rows) {
  std::size_t ws = 5, wm = 6;
  for (const BenchRow& r : rows) {
    ws = std::max(ws, r.stage.size());
    wm = std::max(wm, r.metric.size());
  }
  std::printf("%-*s  %-*s  %12s  %-5s  %-12s  %s\n", int(ws), "stage", int(wm), "metric", "value", "unit", "target",
              "ok");
  for (const BenchRow& r : rows)
    std::printf("%-*s  %-*s  %12.5g  %-5s  %-12s  %s\n", int(ws), r.stage.c_str(), int(wm), r.metric.c_str(), r.value,
                r.unit.c_str(), r.target.c_str(), r.pass ? "yes" : "NO");
}

/// Writes the rows as a JSON list (a non-finite value becomes null). False if the file cannot
/// be written (after printing why on stderr).
inline bool writeBenchRows(const std::string& path, const std::vector<BenchRow>& rows) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "bench: cannot write %s: %s\n", path.c_str(), std::strerror(errno));
    return false;
  }
  std::fprintf(f, "[\n");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const BenchRow& r = rows[i];
    char value[40];
    if (std::isfinite(r.value))
      std::snprintf(value, sizeof(value), "%.9g", r.value);
    else
      std::snprintf(value, sizeof(value), "null");
    std::fprintf(f, " {\"stage\": \"%s\", \"metric\": \"%s\", \"value\": %s, \"unit\": \"%s\", \"target\": \"%s\", "
                    "\"pass\": %s}%s\n",
                 r.stage.c_str(), r.metric.c_str(), value, r.unit.c_str(), r.target.c_str(), r.pass ? "true" : "false",
                 i + 1 < rows.size() ? "," : "");
  }
  std::fprintf(f, "]\n");
  return std::fclose(f) == 0;
}

}  // namespace uav_indoor_nav
