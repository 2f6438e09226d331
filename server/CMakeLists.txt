# craterd: the gRPC impact service, in rooms (docs/server.md). It links no HDF5 and no MPI (the
# parallel HDF5 build is not thread-safe): result files are streamed as bytes, and what it needs
# of the solver's files (checksums, run summaries, checkpoint names) is in crater_files. The
# test py_craterd_links checks the executable's libraries.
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

# The rooms, lowest first: a room uses only those above it in this list (docs/server.md).
add_subdirectory(common)
add_subdirectory(config)
add_subdirectory(store)
add_subdirectory(launch)
add_subdirectory(jobs)
add_subdirectory(studies)
add_subdirectory(api)
add_subdirectory(dashboard)

# The daemon: the rooms put together (daemon.cpp) and started (craterd_main.cpp).
add_library(craterd_core STATIC daemon.cpp)
target_include_directories(craterd_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_core PUBLIC craterd_api craterd_dashboard craterd_studies
  craterd_jobs craterd_launch craterd_store craterd_config craterd_common gRPC::grpc++
  gRPC::grpc++_reflection)
target_compile_options(craterd_core PRIVATE ${CRATER_WARNINGS})

add_executable(craterd craterd_main.cpp)
target_link_libraries(craterd PRIVATE craterd_core crater_command_line)
# DownloadStudy's file is made by crater-study-pack next to crater-solve (study_pack.hpp).
add_dependencies(craterd crater-study-pack)
add_dependencies(craterd craterd_dashboard_pages)
target_compile_options(craterd PRIVATE ${CRATER_WARNINGS})

install(TARGETS craterd RUNTIME DESTINATION bin)
