# The DEM engine, the spec adapter and the executables: one library per folder of crater/
# (docs/engine.md, "Where things live"), each linking exactly the folders its files include, so
# that the arrows between folders run one way, lowest first below (tests/py_include_circles.py
# checks both). Header-only folders are INTERFACE libraries; a static library linked in a circle
# would not link.

# crater_folder(<target> <folder>): the STATIC library of the .cpp files in crater/<folder>/
# (not its subfolders: a subfolder is a library of its own).
function(crater_folder target folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/crater/${folder}/*.cpp)
  add_library(${target} STATIC ${sources})
  target_compile_options(${target} PRIVATE ${CRATER_WARNINGS})
endfunction()

# core/: the vector type, intervals, memory footprints; the include root and the version.
add_library(crater_core INTERFACE)
target_include_directories(crater_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(crater_core INTERFACE Eigen3::Eigen)
target_compile_definitions(crater_core INTERFACE CRATER_VERSION="${PROJECT_VERSION}")

# contact/: the contact law, its sub-model registry and the pair coefficients.
crater_folder(crater_contact contact)
target_link_libraries(crater_contact PUBLIC crater_core)

# state/: the plain types every layer above passes: the scene, the bodies, a prepared bed and a
# checkpoint, a run's results and progress.
add_library(crater_state INTERFACE)
target_link_libraries(crater_state INTERFACE crater_core crater_contact)

# admission/: a scene's admission rules (field ranges, the time step, the impact's limits),
# shared by the engine, the spec adapter, the model reductions and the server.
crater_folder(crater_admission admission)
target_link_libraries(crater_admission PUBLIC crater_core crater_contact crater_state)

# model/scaling/: the literature's scaling laws (PHYSICS.md, "Correlations from the literature"):
# one implementation, linked into the model reductions (the auto-sizing) and exported through a C
# ABI as the shared library crater_scaling, which the Python analysis loads (crater_client.scaling).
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

# model/: model reductions applied to a scene before it runs, and the measured catalogue they are
# chosen from (docs/model/model_catalogue.csv, compiled in so that solver and server agree).
set(CRATER_MODEL_CATALOGUE ${PROJECT_SOURCE_DIR}/docs/model/model_catalogue.csv)
file(READ ${CRATER_MODEL_CATALOGUE} CRATER_MODEL_CATALOGUE_CSV)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CRATER_MODEL_CATALOGUE})
configure_file(crater/model/model_catalogue_data.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/model_catalogue_data.cpp @ONLY)
crater_folder(crater_model model)
target_sources(crater_model PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/model_catalogue_data.cpp)
target_link_libraries(crater_model PUBLIC crater_admission crater_state crater_scaling_laws)

# files/: the files that need no HDF5: atomic writes, SHA-256 checksums (OpenSSL), the run
# summary's entries, checkpoint files' names. craterd links these and not crater_io
# (server/CMakeLists.txt).
crater_folder(crater_files files)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(crater_files PUBLIC crater_state OpenSSL::Crypto)

# io/: HDF5 results (H5MD + XDMF), prepared-bed files, checkpoints.
crater_folder(crater_io io)
target_link_libraries(crater_io PUBLIC crater_core crater_files crater_state HDF5::HDF5 MPI::MPI_C)

# neighbor/: cells, the pair list, hot skins, the storage order.
crater_folder(crater_neighbor neighbor)
target_link_libraries(crater_neighbor PUBLIC crater_core crater_contact crater_state)

# forces/: the force loops over pairs, walls and the projectile.
crater_folder(crater_forces forces)
target_link_libraries(crater_forces PUBLIC crater_contact crater_neighbor crater_state)

# parallel/: ranks: decomposition, ghosts, migration, gathering, behind the Communicator
# interface.
crater_folder(crater_parallel parallel)
target_link_libraries(crater_parallel PUBLIC crater_core crater_neighbor crater_state)

# mpi/: the Open MPI communicator; the engine itself sees only crater/parallel/communicator.hpp.
crater_folder(crater_mpi mpi)
target_link_libraries(crater_mpi PUBLIC crater_parallel MPI::MPI_CXX)

# diagnostics/: measurements on a state (energy, θ, height maps, φ(y), the projectile probe).
crater_folder(crater_diagnostics diagnostics)
target_link_libraries(crater_diagnostics PUBLIC crater_contact crater_forces crater_neighbor
                      crater_parallel crater_state)

# simulation/: the Simulation and its step, the step's plug-ins (quiescence), the run's own
# accounting.
crater_folder(crater_simulation simulation)
target_link_libraries(crater_simulation PUBLIC crater_core crater_contact crater_diagnostics
                      crater_forces crater_neighbor crater_parallel crater_state)

# observers/: what watches the impact's steps, and the stop signal.
crater_folder(crater_observers observers)
target_link_libraries(crater_observers PUBLIC crater_diagnostics crater_parallel crater_simulation
                      crater_state)

# spec/: the one adapter between the protobuf spec and the solver's plain types.
crater_folder(crater_spec spec)
target_link_libraries(crater_spec PUBLIC crater_admission crater_contact crater_files
                      crater_parallel crater_state crater_proto)

# The files at the top of crater/, the assembly: the run plan, bed preparation, the impact run and
# their checkpoints.
crater_folder(crater_engine .)
target_link_libraries(crater_engine PUBLIC crater_admission crater_contact crater_diagnostics
                      crater_model crater_observers crater_parallel crater_simulation crater_state)

# analysis/: probes that run small simulations (the stability map, packings).
crater_folder(crater_analysis analysis)
target_link_libraries(crater_analysis PUBLIC crater_engine crater_admission crater_contact
                      crater_diagnostics crater_forces crater_simulation crater_state)

# run/: a solver run's plumbing between the engine and its files: where the bed comes from and
# goes (the bed cache's policy) and what the run reports on stdout and in its event log.
crater_folder(crater_run run)
target_link_libraries(crater_run PUBLIC crater_engine crater_files crater_io crater_parallel
                      crater_spec crater_state)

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
target_link_libraries(crater-stability-map PRIVATE crater_analysis)

install(TARGETS crater-solve crater-bench crater-stability-map crater-study-pack crater-insert RUNTIME DESTINATION bin)
# Beside bin/, where crater_client.scaling looks for it (<prefix>/lib).
install(TARGETS crater_scaling LIBRARY DESTINATION lib)
