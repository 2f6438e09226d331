// Drives studies: queues the member jobs a study does not have yet (at submission, and after a
// daemon died between storing a study and queueing all of it), follows their states in the job
// store, records each change (and each finished run's row) in the study's log, cancels the
// members of a cancelled study, and ends the study when every member has ended. Member jobs
// carry the request id "study-<study id>-<index>", so queueing one twice finds the first: a
// member is never lost and never runs twice, whatever moment the daemon is killed at.
#pragma once

#include <mutex>
#include <string>

#include "server/common/periodic_thread.hpp"
#include "server/jobs/job_layout.hpp"
#include "server/jobs/scheduler.hpp"
#include "server/store/job_store.hpp"
#include "server/store/study_store.hpp"

namespace craterd {

class StudyMonitor {
 public:
  // packer: crater-study-pack, run when a study ends (study_pack.hpp).
  StudyMonitor(StudyStore& studies, JobStore& jobs, Scheduler& scheduler, JobLayout layout,
               std::filesystem::path packer,
               std::chrono::milliseconds poll_interval = std::chrono::milliseconds(300));
  ~StudyMonitor();
  StudyMonitor(const StudyMonitor&) = delete;
  StudyMonitor& operator=(const StudyMonitor&) = delete;

  void Start();
  void Stop();
  // Queues the study's members that have no job yet and brings its state up to date now.
  void Update(const std::string& study_id);
  // Something changed (a study was submitted or cancelled): look again soon.
  void Wake();
  // Makes the study's HDF5 file (DownloadStudy); false with *error when the packer failed.
  bool Pack(const std::string& study_id, std::string* error);

  // The study's HDF5 file for a download (DownloadStudy, the dashboard's study.h5): there once
  // the study has ended, packed now if it is missing (a daemon stopped before packing, a file
  // deleted); else why not, in words for the caller's refusal.
  struct StudyFile {
    enum class Outcome { kReady, kNotEnded, kPackFailed };
    Outcome outcome = Outcome::kReady;
    std::filesystem::path path;  // kReady
    std::string message;         // otherwise
  };
  StudyFile FileToServe(const crater::v1::Study& study);

 private:
  void Run();
  void QueueMissing(const std::string& study_id, const std::string& owner,
                    std::vector<MemberRecord>& members);
  std::string QueueMember(const std::string& study_id, const std::string& owner,
                          const MemberRecord& m);
  void CancelMembers(const std::string& study_id, const std::string& by,
                     std::vector<MemberRecord>& members);
  void Follow(const std::string& study_id, std::vector<MemberRecord>& members);
  void Settle(const crater::v1::Study& study, const std::vector<MemberRecord>& members);

  StudyStore& studies_;
  JobStore& jobs_;
  Scheduler& scheduler_;
  JobLayout layout_;
  std::filesystem::path packer_;
  std::mutex update_mutex_;  // one Update at a time (the thread's and a submission's)
  std::mutex pack_mutex_;    // one packer at a time: they would share the temporary files
  PeriodicThread thread_;    // rounds of Run, every poll_interval
};

}  // namespace craterd
