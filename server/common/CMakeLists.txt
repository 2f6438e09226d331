# The room every other one may use, and the client too: what a job's state
# means (job_state.hpp, header only), the structured log, the data disk's free space, a
# periodic thread and a pool of threads for posted tasks; nothing of how jobs run.
add_library(craterd_common STATIC disk_space.cpp periodic_thread.cpp service_log.cpp
  task_pool.cpp)
target_include_directories(craterd_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_common PUBLIC crater_grpc_proto crater_files)
target_compile_options(craterd_common PRIVATE ${CRATER_WARNINGS})
