// What the benchmarks share: a console reporter that also keeps each run's counters and time
// for the ratio summary a benchmark prints at the end.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace geomloss::bench {

// Console output as usual (colours only on a terminal), with the names shown without Google
// Benchmark's "/real_time" and "/iterations:N" suffixes (--benchmark_filter still sees them);
// every run that did not fail is kept by that name.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  RecordingReporter() : ConsoleReporter(isatty(fileno(stdout)) ? OO_Defaults : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    std::vector<Run> shown = runs;
    for (Run& run : shown) {
      run.run_name.time_type.clear();
      run.run_name.iterations.clear();
      if (run.error_occurred) continue;
      const std::string name = run.benchmark_name();
      for (const auto& [counter, value] : run.counters) counters[name][counter] = value.value;
      seconds[name] = run.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
    }
    ConsoleReporter::ReportRuns(shown);
  }

  // A counter of a run (e.g. "items_per_second"), 0 when the run or the counter is missing.
  double counter(const std::string& run, const std::string& name) const {
    const auto r = counters.find(run);
    if (r == counters.end()) return 0;
    const auto c = r->second.find(name);
    return c == r->second.end() ? 0 : c->second;
  }

  std::map<std::string, std::map<std::string, double>> counters;
  std::map<std::string, double> seconds;  // per iteration
};

// The 1-minute load average (/proc/loadavg), -1 when unknown: printed beside timings, since a
// loaded machine makes them meaningless.
inline double load_average() {
  double l = -1;
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}

}  // namespace geomloss::bench
