# Starting, watching and stopping a job's solver: on this machine or through Slurm. The engine
# gives the Slurm backend the solver's own time-step choice for its time limits (job_cost).
add_library(craterd_launch STATIC job_cost.cpp local_launcher.cpp slurm_commands.cpp
  slurm_launcher.cpp)
target_include_directories(craterd_launch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_launch PUBLIC crater_grpc_proto crater_engine crater_spec)
target_compile_options(craterd_launch PRIVATE ${CRATER_WARNINGS})
