#include "server/jobs/job_intake.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "crater/spec/event_log.hpp"
#include "server/jobs/job_id.hpp"

namespace craterd {
namespace {

namespace fs = std::filesystem;

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary);
  file << text;
  if (!file) throw std::runtime_error("cannot write " + path.string());
}

void WriteJobFiles(const JobLayout& layout, const crater::v1::Job& job) {
  fs::create_directories(layout.dir(job.id()));
  try {
    WriteFile(layout.spec(job.id()), job.spec_json());
    crater::append_event(layout.events(job.id()), crater::state_event(crater::v1::QUEUED, ""));
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(layout.dir(job.id()), ignored);
    throw;
  }
}

}  // namespace

CreateResult QueueJob(JobStore& store, const JobLayout& layout, crater::v1::Job draft,
                      int max_active) {
  draft.set_id(NewJobId());
  WriteJobFiles(layout, draft);
  CreateResult result = store.Create(draft, max_active);
  if (result.outcome != CreateOutcome::kCreated) fs::remove_all(layout.dir(draft.id()));
  return result;
}

}  // namespace craterd
