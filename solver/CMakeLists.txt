# The DEM engine as small libraries on plain C++ types, the spec adapter, and the executables.
add_library(crater_core INTERFACE)
target_include_directories(crater_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(crater_core INTERFACE Eigen3::Eigen)
target_compile_definitions(crater_core INTERFACE CRATER_VERSION="${PROJECT_VERSION}")

# Scene admission rules (field ranges, time-step and impact limits), shared by the engine, the spec
# adapter, the model reductions and the server.
add_library(crater_validation STATIC crater/admission/scene_validation.cpp crater/admission/time_step.cpp
            crater/contact/contact_forms.cpp crater/admission/impact_admission.cpp)
target_link_libraries(crater_validation PUBLIC crater_core)
target_compile_options(crater_validation PRIVATE ${CRATER_WARNINGS})

# Physics, neighbour search, integration, bed preparation, impact, diagnostics.
file(GLOB_RECURSE CRATER_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crater/*.cpp)
list(FILTER CRATER_ENGINE_SOURCES EXCLUDE REGEX "/crater/(spec/|io/|files/|model/|run/|admission/|mpi/|contact/contact_forms\\.cpp$)")
add_library(crater_engine STATIC ${CRATER_ENGINE_SOURCES})
target_link_libraries(crater_engine PUBLIC crater_core crater_validation crater_model)
target_compile_options(crater_engine PRIVATE ${CRATER_WARNINGS})

# The Open MPI communicator; the engine itself sees only crater/parallel/communicator.hpp.
add_library(crater_mpi STATIC ${CMAKE_CURRENT_SOURCE_DIR}/crater/mpi/mpi_communicator.cpp)
target_link_libraries(crater_mpi PUBLIC crater_core MPI::MPI_CXX)
target_compile_options(crater_mpi PRIVATE ${CRATER_WARNINGS})

# The files that need no HDF5: atomic writes, SHA-256 checksums (OpenSSL), the run summary and
# checkpoint files' names. craterd links these and not crater_io (server/CMakeLists.txt).
file(GLOB CRATER_FILES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crater/files/*.cpp)
add_library(crater_files STATIC ${CRATER_FILES_SOURCES})
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(crater_files PUBLIC crater_core OpenSSL::Crypto)
target_compile_options(crater_files PRIVATE ${CRATER_WARNINGS})

# HDF5 results (H5MD + XDMF), prepared-bed files, checkpoints.
file(GLOB CRATER_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crater/io/*.cpp)
add_library(crater_io STATIC ${CRATER_IO_SOURCES})
target_link_libraries(crater_io PUBLIC crater_core crater_files HDF5::HDF5 MPI::MPI_C)
target_compile_options(crater_io PRIVATE ${CRATER_WARNINGS})

# The literature's scaling laws (PHYSICS.md, "Correlations from the literature"): one
# implementation, linked into the model reductions (the auto-sizing) and exported through a C ABI
# as the shared library crater_scaling, which the Python analysis loads (crater_client.scaling).
add_library(crater_scaling_laws STATIC crater/model/scaling/lambert_w.cpp
            crater/model/scaling/impact_scales.cpp crater/model/scaling/crater_size_laws.cpp
            crater/model/scaling/katsuragi_durian.cpp crater/model/scaling/expected_crater.cpp)
target_include_directories(crater_scaling_laws PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# PIC to go into the shared library; hidden so that it exports only the C functions.
set_target_properties(crater_scaling_laws PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(crater_scaling_laws PRIVATE ${CRATER_WARNINGS})
add_library(crater_scaling SHARED crater/model/scaling/scaling_c_api.cpp)
target_link_libraries(crater_scaling PRIVATE crater_scaling_laws)
set_target_properties(crater_scaling PROPERTIES CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
target_compile_options(crater_scaling PRIVATE ${CRATER_WARNINGS})

# Model reductions applied to a scene before it runs, and the measured catalogue they are chosen
# from (docs/model/model_catalogue.csv, compiled in so that solver and server agree).
set(CRATER_MODEL_CATALOGUE ${PROJECT_SOURCE_DIR}/docs/model/model_catalogue.csv)
file(READ ${CRATER_MODEL_CATALOGUE} CRATER_MODEL_CATALOGUE_CSV)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CRATER_MODEL_CATALOGUE})
configure_file(crater/model/model_catalogue_data.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/model_catalogue_data.cpp @ONLY)
file(GLOB CRATER_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crater/model/*.cpp)
add_library(crater_model STATIC ${CRATER_MODEL_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/model_catalogue_data.cpp)
target_link_libraries(crater_model PUBLIC crater_core crater_validation crater_scaling_laws)
target_compile_options(crater_model PRIVATE ${CRATER_WARNINGS})

# The one adapter between the protobuf spec and the solver's plain types.
file(GLOB CRATER_SPEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crater/spec/*.cpp)
add_library(crater_spec STATIC ${CRATER_SPEC_SOURCES})
target_link_libraries(crater_spec PUBLIC crater_core crater_proto crater_validation crater_files)
target_compile_options(crater_spec PRIVATE ${CRATER_WARNINGS})

# A solver run's plumbing between the engine and its files: where the bed comes from and goes
# (the bed cache's policy) and what the run reports on stdout and in its event log.
file(GLOB CRATER_RUN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crater/run/*.cpp)
add_library(crater_run STATIC ${CRATER_RUN_SOURCES})
target_link_libraries(crater_run PUBLIC crater_engine crater_io crater_spec)
target_compile_options(crater_run PRIVATE ${CRATER_WARNINGS})

# The executables' one command-line parser (--help, --version, unknown options refused); craterd
# uses it too.
add_library(crater_command_line STATIC apps/command_line.cpp)
target_include_directories(crater_command_line PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(crater_command_line PUBLIC crater_core)
target_compile_options(crater_command_line PRIVATE ${CRATER_WARNINGS})

foreach(app crater-solve crater-bench crater-stability-map crater-study-pack crater-insert)
  string(REPLACE "-" "_" app_source ${app})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/apps/${app_source}.cpp)
    add_executable(${app} apps/${app_source}.cpp)
    target_link_libraries(${app} PRIVATE crater_run crater_engine crater_io crater_spec
                          crater_mpi crater_command_line)
    target_compile_options(${app} PRIVATE ${CRATER_WARNINGS})
  endif()
endforeach()

install(TARGETS crater-solve crater-bench crater-stability-map crater-study-pack crater-insert RUNTIME DESTINATION bin)
# Beside bin/, where crater_client.scaling looks for it (<prefix>/lib).
install(TARGETS crater_scaling LIBRARY DESTINATION lib)
