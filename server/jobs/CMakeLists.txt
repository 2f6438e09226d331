# A job's life in the daemon: admission, identity and access, the queue and its fair share,
# the launches' events relayed to watchers, the outcome and the result's integrity.
add_library(craterd_jobs STATIC auth.cpp bed_catalog.cpp event_relay.cpp fair_share.cpp
  job_access.cpp job_id.cpp job_intake.cpp job_outcome.cpp log_state.cpp request_validation.cpp
  result_integrity.cpp run_summary.cpp scheduler.cpp submission_rate.cpp)
target_include_directories(craterd_jobs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_jobs PUBLIC craterd_store craterd_launch craterd_common
  craterd_config_proto crater_grpc_proto crater_spec crater_files crater_engine gRPC::grpc++)
target_compile_options(craterd_jobs PRIVATE ${CRATER_WARNINGS})
