// The few Slurm client commands `illum farm` uses, run as subprocesses (app/subprocess.h):
// sbatch to submit, squeue (then sacct, where accounting exists) for job states, scontrol for
// exit codes and to release a dependency, scancel. No scheduling of our own.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace illum {

struct SlurmJob {
  std::string id;      // "12" or, for an array task, "12_3"
  std::string state;   // PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, ...
  std::string reason;  // why pending (Dependency, DependencyNeverSatisfied, Resources, ...)
  std::string nodes;
};

// Submits `argv` (an sbatch --parsable command line); on success `jobId` is the new job's id.
// Returns "" or what went wrong (sbatch missing, refused: its message).
std::string sbatchSubmit(const std::vector<std::string>& argv, std::string& jobId);

// States of the jobs (array jobs expanded into their tasks), keyed by id. squeue answers for
// jobs the controller still holds; sacct fills in older ones where accounting is enabled.
// `error` gets a message when neither could be asked.
std::map<std::string, SlurmJob> slurmJobs(const std::vector<std::string>& jobIds,
                                          std::string* error = nullptr);

// A job that has not finished: pending, running, requeued, suspended, ...
bool slurmActive(const std::string& state);

// The job's exit code from scontrol (ExitCode=N:S), or -1 when unknown.
int slurmExitCode(const std::string& jobId);

// Clears a pending job's dependency so that it may start ("" or an error).
std::string slurmReleaseDependency(const std::string& jobId);

// Cancels a job ("" or an error).
std::string slurmCancel(const std::string& jobId);

}  // namespace illum
