# Studies: a grid of specs expanded, admitted, run as jobs, tabled and packed.
add_library(craterd_studies STATIC study_access.cpp study_admission.cpp study_expansion.cpp
  study_monitor.cpp study_pack.cpp study_table.cpp)
target_include_directories(craterd_studies PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_studies PUBLIC craterd_jobs craterd_store craterd_launch
  crater_grpc_proto crater_spec crater_engine)
target_compile_options(craterd_studies PRIVATE ${CRATER_WARNINGS})
