// How a job enters the daemon, the same for SubmitImpact and PrepareBed and for a study's
// members: its directory, spec.json and QUEUED event exist before its row does, so the
// scheduler never sees a job without its files; a refused or duplicate job's files are
// removed again.
#pragma once

#include "crater/v1/service.pb.h"
#include "server/jobs/job_layout.hpp"
#include "server/store/job_store.hpp"

namespace craterd {

// Gives draft (its owner, kind, request id, spec, grains and bed hash set) a new id, writes
// its files and stores it (JobStore::Create with max_active). Throws when a file cannot be
// written (the directory removed again) or the store fails; waking the scheduler for a
// created job is the caller's.
CreateResult QueueJob(JobStore& store, const JobLayout& layout, crater::v1::Job draft,
                      int max_active);

}  // namespace craterd
