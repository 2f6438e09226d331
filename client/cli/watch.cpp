#include "watch.hpp"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "crater/v1/scene.pb.h"
#include "live_view.hpp"

namespace crater_cli {
namespace {

namespace v1 = crater::v1;

// The projectile's radius and gravity from the job's spec (the scene's defaults when absent).
LiveView view_for(Session& s, const std::string& job_id) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  v1::Job job;
  check(s.stub().GetJob(s.context().get(), request, &job));
  v1::SceneSpec spec;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;
  const bool parsed =
      google::protobuf::util::JsonStringToMessage(job.spec_json(), &spec, options).ok();
  const double diameter =
      parsed && spec.projectile().has_diameter() ? spec.projectile().diameter() : 0.015;
  const double gravity = parsed && spec.numerics().has_gravity() ? spec.numerics().gravity() : 9.81;
  return LiveView(0.5 * diameter, gravity);
}

}  // namespace

int watch(Session& s, const std::string& job_id) {
  v1::WatchJobRequest request;
  request.set_job_id(job_id);
  LiveView view = view_for(s, job_id);
  v1::JobState final_state = v1::JOB_STATE_UNSPECIFIED;
  int failures = 0;
  for (;;) {
    auto context = s.stream_context();
    auto reader = s.stub().WatchJob(context.get(), request);
    v1::WatchJobResponse response;
    while (reader->Read(&response)) {
      failures = 0;
      if (!response.has_event()) continue;
      const v1::JobEvent& e = response.event();
      request.set_after_seq(e.seq());
      view.show(e);
      if (e.has_state()) final_state = e.state().state();
    }
    const grpc::Status status = reader->Finish();
    if (status.ok()) break;
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE) check(status);
    if (++failures >= kWatchAttempts) {
      view.end_line();
      throw CliError{7, "server unreachable: " + unreachable_message(status) + " (" +
                            std::to_string(failures) + " attempts; resume with `crater watch " +
                            job_id + "`)"};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(8000, 500 << (failures - 1))));
  }
  view.end_line();
  if (final_state == v1::FAILED) return 8;
  if (final_state == v1::CANCELLED) return 9;
  return 0;
}

}  // namespace crater_cli
