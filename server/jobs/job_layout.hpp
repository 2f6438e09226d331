// Where a job's files live: one directory per job (DESIGN.md "one job = one directory").
//   <data_dir>/jobs.sqlite          the job store
//   <data_dir>/studies.sqlite       the study store (studies, members, study event logs)
//   <data_dir>/studies/<id>/study.h5  a study's table and members' series (DownloadStudy)
//   <data_dir>/jobs/<id>/spec.json  the submitted spec, verbatim
//                        events.log the event log (delimited crater.v1.JobEvent)
//                        result.h5, result.xmf, summary.json, crater.json   written by crater-solve
//                        solver.log, solver.err                its stdout and stderr
//   <data_dir>/beds/                prepared beds shared by all jobs (default bed cache)
#pragma once

#include <filesystem>
#include <string>

namespace craterd {

class JobLayout {
 public:
  explicit JobLayout(std::filesystem::path data_dir) : data_dir_(std::move(data_dir)) {}

  std::filesystem::path store() const { return data_dir_ / "jobs.sqlite"; }
  std::filesystem::path study_store() const { return data_dir_ / "studies.sqlite"; }
  std::filesystem::path jobs_dir() const { return data_dir_ / "jobs"; }
  // id must have passed IsValidJobId (study ids have the same form).
  std::filesystem::path study_dir(const std::string& id) const { return data_dir_ / "studies" / id; }
  std::filesystem::path study_h5(const std::string& id) const { return study_dir(id) / "study.h5"; }
  // id must have passed IsValidJobId: it becomes a path component.
  std::filesystem::path dir(const std::string& id) const { return data_dir_ / "jobs" / id; }
  std::filesystem::path spec(const std::string& id) const { return dir(id) / "spec.json"; }
  std::filesystem::path events(const std::string& id) const { return dir(id) / "events.log"; }
  std::filesystem::path result_h5(const std::string& id) const { return dir(id) / "result.h5"; }
  std::filesystem::path result_xmf(const std::string& id) const { return dir(id) / "result.xmf"; }
  std::filesystem::path summary(const std::string& id) const { return dir(id) / "summary.json"; }
  std::filesystem::path solver_stdout(const std::string& id) const { return dir(id) / "solver.log"; }
  std::filesystem::path solver_stderr(const std::string& id) const { return dir(id) / "solver.err"; }

 private:
  std::filesystem::path data_dir_;
};

}  // namespace craterd
