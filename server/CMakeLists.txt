# craterd: the gRPC impact service. It never links HDF5 (the parallel build is not
# thread-safe); result files are streamed as bytes. The engine library (no HDF5, no MPI) gives
# it the solver's own time-step choice for the Slurm backend's time limits.
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's libcpp-httplib-dev: the header plus a shared library built with OpenSSL, zlib and
# brotli; its .pc file carries the matching CPPHTTPLIB_*_SUPPORT defines. Only those defines
# and the library are taken: its -I/usr/include would put the system directory ahead of the
# compiler's own and break libstdc++'s #include_next.
pkg_check_modules(HTTPLIB REQUIRED cpp-httplib>=0.11)
find_library(HTTPLIB_LIBRARY NAMES cpp-httplib HINTS ${HTTPLIB_LIBRARY_DIRS} REQUIRED)
add_library(crater_httplib INTERFACE)
target_link_libraries(crater_httplib INTERFACE ${HTTPLIB_LIBRARY} OpenSSL::SSL OpenSSL::Crypto)
target_compile_definitions(crater_httplib INTERFACE CPPHTTPLIB_OPENSSL_SUPPORT CPPHTTPLIB_ZLIB_SUPPORT
  CPPHTTPLIB_BROTLI_SUPPORT)

# The daemon's own config message (not part of the public crater.v1 API).
add_library(craterd_config_proto STATIC ${CMAKE_CURRENT_SOURCE_DIR}/craterd_config.proto)
target_link_libraries(craterd_config_proto PUBLIC protobuf::libprotobuf)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/generated/server)
# Generated into generated/server/ so that sources include "server/craterd_config.pb.h".
protobuf_generate(TARGET craterd_config_proto LANGUAGE cpp
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/server)
target_include_directories(craterd_config_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_library(craterd_core STATIC
  api/call_log_interceptor.cpp common/service_log.cpp
  auth.cpp bed_catalog.cpp config.cpp daemon.cpp event_relay.cpp fair_share.cpp file_stream.cpp impact_service.cpp job_cost.cpp
  job_id.cpp job_outcome.cpp job_store.cpp local_launcher.cpp parse_failure_interceptor.cpp
  request_validation.cpp result_integrity.cpp scheduler.cpp
  sha256.cpp disk_space.cpp slurm_commands.cpp slurm_launcher.cpp sqlite_open.cpp submission_rate.cpp
  study_access.cpp study_admission.cpp study_expansion.cpp study_monitor.cpp study_pack.cpp study_service.cpp study_store.cpp study_table.cpp
  dashboard/access.cpp dashboard/api_routes.cpp dashboard/dashboard_server.cpp dashboard/event_stream.cpp
  dashboard/live_status.cpp dashboard/page_routes.cpp dashboard/sessions.cpp dashboard/elastic_pool.cpp dashboard/static_pages.cpp
  dashboard/event_json_cache.cpp dashboard/responses.cpp dashboard/study_routes.cpp
  dashboard/metrics.cpp dashboard/views.cpp)
target_include_directories(craterd_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_core PUBLIC
  crater_grpc_proto craterd_config_proto crater_spec crater_engine gRPC::grpc++ gRPC::grpc++_reflection
  SQLite::SQLite3 OpenSSL::Crypto crater_httplib)
target_compile_options(craterd_core PRIVATE ${CRATER_WARNINGS})

add_executable(craterd craterd_main.cpp)
target_link_libraries(craterd PRIVATE craterd_core crater_command_line)
# DownloadStudy's file is made by crater-study-pack next to crater-solve (study_pack.hpp).
add_dependencies(craterd crater-study-pack)
target_compile_options(craterd PRIVATE ${CRATER_WARNINGS})

install(TARGETS craterd RUNTIME DESTINATION bin)

# The dashboard's pages: copied next to the build tree's craterd as they are installed next to
# the installed one (../share/crater/dashboard from craterd's directory), so both find them
# without configuration.
file(GLOB CRATER_DASHBOARD_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/static/*)
set(CRATER_DASHBOARD_BUILD_DIR ${PROJECT_BINARY_DIR}/share/crater/dashboard)
add_custom_target(craterd_dashboard_pages ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CRATER_DASHBOARD_BUILD_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CRATER_DASHBOARD_FILES} ${CRATER_DASHBOARD_BUILD_DIR}
  DEPENDS ${CRATER_DASHBOARD_FILES}
  COMMENT "Copying the dashboard pages")
add_dependencies(craterd craterd_dashboard_pages)
install(FILES ${CRATER_DASHBOARD_FILES} DESTINATION share/crater/dashboard)
