# The SQLite stores of jobs and studies.
add_library(craterd_store STATIC job_store.cpp sqlite_database.cpp sqlite_open.cpp study_store.cpp)
target_include_directories(craterd_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_store PUBLIC craterd_common crater_grpc_proto SQLite::SQLite3)
target_compile_options(craterd_store PRIVATE ${CRATER_WARNINGS})
