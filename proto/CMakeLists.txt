# Generated protobuf code lives in its own target (as in gRPC's route_guide).
file(GLOB CRATER_PROTOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crater/v1/*.proto)
add_library(crater_proto STATIC ${CRATER_PROTOS})
target_link_libraries(crater_proto PUBLIC protobuf::libprotobuf)
protobuf_generate(TARGET crater_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(crater_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(crater_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

# gRPC service stubs for ImpactService and StudyService (their messages are in crater_proto above).
find_package(gRPC CONFIG REQUIRED)
add_library(crater_grpc_proto STATIC ${CMAKE_CURRENT_SOURCE_DIR}/crater/v1/service.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/crater/v1/study.proto)
target_link_libraries(crater_grpc_proto PUBLIC crater_proto gRPC::grpc++)
protobuf_generate(TARGET crater_grpc_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(crater_grpc_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
