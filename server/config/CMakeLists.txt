# The daemon's own config message (not part of the public crater.v1 API) and its loading.
add_library(craterd_config_proto STATIC ${CMAKE_CURRENT_SOURCE_DIR}/craterd_config.proto)
target_link_libraries(craterd_config_proto PUBLIC protobuf::libprotobuf)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/generated/server/config)
# Generated into generated/server/config/ so that sources include
# "server/config/craterd_config.pb.h".
protobuf_generate(TARGET craterd_config_proto LANGUAGE cpp
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated/server/config)
target_include_directories(craterd_config_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_library(craterd_config STATIC config.cpp)
target_include_directories(craterd_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(craterd_config PUBLIC craterd_config_proto)
target_compile_options(craterd_config PRIVATE ${CRATER_WARNINGS})
