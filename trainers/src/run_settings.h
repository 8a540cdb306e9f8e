// The settings a training run starts with: checked, decided for a resume (the option table's
// rule), agreed between the ranks of a data-parallel run; and the run's status names. Private
// to the trainers (training.cpp).
#pragma once

#include <string>

#include "geomloss/trainers/distributed.h"
#include "geomloss/trainers/train_settings.h"

namespace geomloss::trainers {

// std::invalid_argument naming the option for settings no run can train with.
void validate(const TrainSettings& s);
// The settings a run trains with: the given ones for a new run; for a resume, the stored
// ones with the new budget, threads, workers and device.
TrainSettings effective_settings(const TrainSettings& given, bool resume);
// The settings every rank of a data-parallel run trains with (rank 0's decision for a resume).
TrainSettings distributed_settings(const TrainSettings& given, bool resume, Communicator& comm);
// Throws on every rank when the ranks' settings differ in anything but the rank-local ones.
void agree_on_settings(const TrainSettings& settings, bool resume, Communicator& comm);
// Intra-op threads when --threads is 0: OMP_NUM_THREADS where set, else the cores (comm: nullptr
// for one process; a rank takes its share).
int default_threads(const Communicator* comm);
// Refuses a network trained on other data than `fingerprint` unless the user allows it.
void check_same_dataset(const TrainSettings& settings, const std::string& network_fingerprint,
                        const std::string& fingerprint, const std::string& what);

}  // namespace geomloss::trainers
