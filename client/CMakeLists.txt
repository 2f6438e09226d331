# The Python client's gRPC stubs, generated from proto/ at build time into
# client/python/crater_client/_generated (ignored by git), so that the package works from the
# source tree (PYTHONPATH=client/python) and installs with them (pip install client/python).
find_program(CRATER_GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
set(CRATER_PY_STUBS ${CMAKE_CURRENT_SOURCE_DIR}/python/crater_client/_generated)
set(CRATER_PY_PROTOS events scene service summary study)
set(CRATER_PY_OUTPUTS)
set(CRATER_PY_INPUTS)
foreach(name ${CRATER_PY_PROTOS})
  list(APPEND CRATER_PY_INPUTS ${PROJECT_SOURCE_DIR}/proto/crater/v1/${name}.proto)
  list(APPEND CRATER_PY_OUTPUTS ${CRATER_PY_STUBS}/crater/v1/${name}_pb2.py)
endforeach()
list(APPEND CRATER_PY_OUTPUTS ${CRATER_PY_STUBS}/crater/v1/service_pb2_grpc.py
  ${CRATER_PY_STUBS}/crater/v1/study_pb2_grpc.py)
list(TRANSFORM CRATER_PY_PROTOS PREPEND crater/v1/ OUTPUT_VARIABLE CRATER_PY_PROTO_ARGS)
list(TRANSFORM CRATER_PY_PROTO_ARGS APPEND .proto)
add_custom_command(
  OUTPUT ${CRATER_PY_OUTPUTS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CRATER_PY_STUBS}
  COMMAND protobuf::protoc -I ${PROJECT_SOURCE_DIR}/proto
          --python_out=${CRATER_PY_STUBS} --grpc_python_out=${CRATER_PY_STUBS}
          --plugin=protoc-gen-grpc_python=${CRATER_GRPC_PYTHON_PLUGIN} ${CRATER_PY_PROTO_ARGS}
  DEPENDS ${CRATER_PY_INPUTS}
  COMMENT "Generating the Python client's stubs"
  VERBATIM)
add_custom_target(crater_python_client ALL DEPENDS ${CRATER_PY_OUTPUTS})
# The project's version (project(VERSION) in the top CMakeLists.txt) for crater_client.__version__
# and pyproject.toml's dynamic version: the one version of every binary, the package and
# summary.json's engine_version.
# No newline: setuptools 66 (Debian 12) reads the file into the version as it is.
file(CONFIGURE OUTPUT ${CRATER_PY_STUBS}/VERSION CONTENT "${PROJECT_VERSION}")

# The command-line client.
# It checks downloads with the daemon's own SHA-256 (server/common, the one room of the server
# the client uses); job_state.hpp there says when a study has ended.
add_executable(crater cli/command_args.cpp cli/crater_cli.cpp cli/crater_study.cpp cli/download.cpp cli/live_view.cpp
               cli/session.cpp cli/watch.cpp)
target_include_directories(crater PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(crater PRIVATE crater_grpc_proto craterd_common)
# `crater plot` runs the Python plots from the source tree (or, installed, share/crater/python).
target_compile_definitions(crater PRIVATE CRATER_PYTHON_DIR="${CMAKE_CURRENT_SOURCE_DIR}/python"
                           CRATER_VERSION="${PROJECT_VERSION}")
target_compile_options(crater PRIVATE ${CRATER_WARNINGS})

install(TARGETS crater RUNTIME DESTINATION bin)
install(DIRECTORY python/crater_client DESTINATION share/crater/python PATTERN "__pycache__" EXCLUDE)
