#include "app/slurm.h"

#include <fmt/format.h>

#include <sstream>

#include "app/subprocess.h"

namespace illum {

namespace {

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string firstLine(const std::string& s) { return trimmed(s.substr(0, s.find('\n'))); }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(s);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

std::string joined(const std::vector<std::string>& ids) {
  std::string s;
  for (const std::string& id : ids) s += (s.empty() ? "" : ",") + id;
  return s;
}

}  // namespace

std::string sbatchSubmit(const std::vector<std::string>& argv, std::string& jobId) {
  const ProcessResult r = runProcess(argv);
  if (r.exitCode == 127 && r.out.empty())
    return fmt::format("cannot run {}: {} (is this a Slurm submit host? Is {} in PATH?)", argv[0],
                       trimmed(r.err), argv[0]);
  if (r.exitCode != 0)
    return fmt::format("{} refused the job (exit {}): {}", argv[0], r.exitCode,
                       trimmed(r.err + r.out));
  // --parsable: "jobid" or "jobid;cluster".
  jobId = firstLine(r.out);
  jobId = jobId.substr(0, jobId.find(';'));
  if (jobId.empty() || jobId.find_first_not_of("0123456789") != std::string::npos)
    return fmt::format("{} printed no job id: '{}'", argv[0], trimmed(r.out));
  return {};
}

std::map<std::string, SlurmJob> slurmJobs(const std::vector<std::string>& jobIds,
                                          std::string* error) {
  std::map<std::string, SlurmJob> jobs;
  if (jobIds.empty()) return jobs;
  auto squeue = [&](const std::string& ids) {
    ProcessResult q =
        runProcess({"squeue", "-h", "-r", "--states=all", "-j", ids, "-o", "%i|%T|%r|%N"});
    if (q.exitCode == 0) {
      std::istringstream lines(q.out);
      for (std::string line; std::getline(lines, line);) {
        const auto f = split(line, '|');
        if (f.size() < 4) continue;
        jobs[f[0]] = {f[0], f[1], f[2], f[3]};
      }
    }
    return q;
  };
  ProcessResult q = squeue(joined(jobIds));
  // squeue refuses the whole list when one id is gone from the controller: ask one by one.
  if (q.exitCode != 0 && q.exitCode != 127 && jobIds.size() > 1)
    for (const std::string& id : jobIds) q = squeue(id);
  // Jobs the controller no longer holds (MinJobAge passed) are in accounting, if any.
  const ProcessResult a =
      runProcess({"sacct", "-n", "-X", "-P", "-j", joined(jobIds), "-o", "JobID,State,NodeList"});
  if (a.exitCode == 0) {
    std::istringstream lines(a.out);
    for (std::string line; std::getline(lines, line);) {
      const auto f = split(line, '|');
      if (f.size() < 3 || jobs.count(f[0])) continue;
      // "CANCELLED by 0" -> CANCELLED
      jobs[f[0]] = {f[0], f[1].substr(0, f[1].find(' ')), "", f[2]};
    }
  }
  if (error && q.exitCode != 0 && a.exitCode != 0)
    *error = q.exitCode == 127 && q.out.empty()
                 ? std::string("squeue not found")
                 : fmt::format("squeue failed (exit {}): {}", q.exitCode, firstLine(q.err + q.out));
  return jobs;
}

bool slurmActive(const std::string& state) {
  for (const char* done : {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "OUT_OF_MEMORY",
                           "NODE_FAIL", "BOOT_FAIL", "DEADLINE", "PREEMPTED", "SPECIAL_EXIT"})
    if (state == done) return false;
  return !state.empty();
}

int slurmExitCode(const std::string& jobId) {
  const ProcessResult r = runProcess({"scontrol", "-o", "show", "job", jobId});
  if (r.exitCode == 0) {
    const size_t at = r.out.find(" ExitCode=");
    if (at != std::string::npos) return std::atoi(r.out.c_str() + at + 10);
  }
  const ProcessResult a = runProcess({"sacct", "-n", "-X", "-P", "-j", jobId, "-o", "ExitCode"});
  if (a.exitCode == 0 && !a.out.empty()) return std::atoi(a.out.c_str());
  return -1;
}

std::string slurmReleaseDependency(const std::string& jobId) {
  const ProcessResult r = runProcess({"scontrol", "update", "JobId=" + jobId, "Dependency="});
  return r.exitCode == 0 ? std::string()
                         : fmt::format("scontrol update JobId={} Dependency= failed: {}", jobId,
                                       trimmed(r.err + r.out));
}

std::string slurmCancel(const std::string& jobId) {
  const ProcessResult r = runProcess({"scancel", jobId});
  return r.exitCode == 0 ? std::string()
                         : fmt::format("scancel {} failed: {}", jobId, trimmed(r.err + r.out));
}

}  // namespace illum
