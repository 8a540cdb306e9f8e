// Runs `geomloss` subcommands as child processes for the orchestrating commands (demo,
// sweep-beta): each step is printed as the command a user would type, and a step whose
// command line is unchanged since its last successful run (a stamp file in its output
// folder) and whose output exists is reused instead of rerun. The stamp is written before a
// step runs, so a step killed half-way is recognised on the next run: a training step then
// continues with --resume from its last checkpoint, any other step starts over.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace geomloss::experiments {

struct StepRecord {
  std::string name;
  std::string command;
  double seconds = 0;
  bool cached = false;
  bool resumed = false;  // a killed training step continued with --resume
  int exit_code = 0;
};

// How a step is rerun after it was killed half-way.
enum class StepKind {
  kRestart,  // remove its output and run it again
  kTraining  // `geomloss train`: continue with --resume when a checkpoint exists
};

class StepRunner {
 public:
  // `geomloss` is the binary that runs the steps (the one without LibTorch, so the steps that
  // need none do not load it; it hands train and eval on). force: rerun cached steps too.
  StepRunner(std::filesystem::path geomloss, bool force);

  // Runs `geomloss ARGS` unless `done_file` exists and `out`'s stamp holds the same command
  // (then the step is "cached"). `out` is removed before a run. A step that exits non-zero but
  // leaves done_file (a diverged training run writes its summary) is recorded and the caller
  // goes on; without done_file it throws naming the step and the command.
  const StepRecord& run(const std::string& name, const std::vector<std::string>& args,
                        const std::filesystem::path& out, const std::filesystem::path& done_file,
                        StepKind kind = StepKind::kRestart);

  // The number of steps the caller will run, for the "[i/n]" of each printed step (0: none).
  void expect_steps(std::size_t total) { total_ = total; }

  const std::vector<StepRecord>& records() const { return records_; }

 private:
  std::string exe_;
  bool force_;
  std::size_t total_ = 0;
  std::vector<StepRecord> records_;
};

}  // namespace geomloss::experiments
