# The gRPC surface: the impact and study services and the interceptor in front of them; the
# watches on the callback API (watch_stream.hpp, their sources job_watch and study_watch).
add_library(craterd_api STATIC call_log_interceptor.cpp file_stream.cpp impact_service.cpp
  job_watch.cpp parse_failure_interceptor.cpp study_service.cpp study_watch.cpp)
target_include_directories(craterd_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_api PUBLIC craterd_studies craterd_jobs craterd_store
  craterd_common craterd_config_proto crater_grpc_proto crater_spec gRPC::grpc++)
target_compile_options(craterd_api PRIVATE ${CRATER_WARNINGS})
