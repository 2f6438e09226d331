# GoogleTest executables, each linked to the libraries it exercises; Python read-back tests
# use Debian's h5py through /usr/bin/python3.
find_package(GTest REQUIRED)
include(GoogleTest)

function(crater_test_executable name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${CRATER_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    CRATER_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CRATER_BINARY_DIR="${PROJECT_BINARY_DIR}")
endfunction()

function(crater_test name)
  crater_test_executable(${name} ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

function(crater_py_test name)
  add_test(NAME ${name} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
    --source-dir ${PROJECT_SOURCE_DIR} --binary-dir ${PROJECT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 900 ${ARGN})
endfunction()

# Spec parsing and validation.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_scene_spec.cpp)
  crater_test(test_scene_spec crater_spec crater_engine)
endif()
# projectile.impact_point: reading, admission, the bed hash.
crater_test(test_impact_point_spec crater_spec crater_engine)
# Admission of what an independent client sent (issue 12): strict JSON, impact limits.
crater_test(test_spec_admission crater_spec crater_engine)
# Model reductions: crater correlations, auto-sizing, the measured catalogue.
crater_test(test_model_reduction crater_spec crater_engine)
# The literature's scaling laws against values worked by hand (issue 17).
crater_test(test_scaling_laws crater_scaling_laws)
# The one SHA-256 (beds, results, downloads) against FIPS 180-2's digests.
crater_test(test_file_checksums crater_files)
# The job event log.
crater_test(test_event_log crater_spec)
# HDF5 results (H5MD file, XDMF sidecar, partial results) and prepared-bed files, sharing
# h5md_test_support.hpp.
foreach(name test_h5md_result test_xdmf_sidecar test_h5md_partial_results test_bed_file)
  crater_test(${name} crater_io)
endforeach()
# Engine tests (contact physics, neighbour lists, integration, bed, impact).
file(GLOB CRATER_ENGINE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_engine_*.cpp)
foreach(source ${CRATER_ENGINE_TESTS})
  get_filename_component(name ${source} NAME_WE)
  crater_test(${name} crater_engine crater_io crater_spec)
endforeach()
# The stability map's probes (analysis/) run on top of the engine.
target_link_libraries(test_engine_stability PRIVATE crater_analysis)
# MPI tests: one test body on 1, 2 and 4 ranks (4 oversubscribed on 2 cores), each compared
# with the serial engine in the same process.
add_executable(test_mpi_engine test_mpi_engine.cpp)
target_link_libraries(test_mpi_engine PRIVATE crater_engine crater_io crater_mpi GTest::gtest)
target_compile_options(test_mpi_engine PRIVATE ${CRATER_WARNINGS})
target_compile_definitions(test_mpi_engine PRIVATE CRATER_BINARY_DIR="${PROJECT_BINARY_DIR}")
foreach(ranks 1 2 4)
  add_test(NAME mpi_engine_${ranks}_ranks
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} $<TARGET_FILE:test_mpi_engine>)
  set_tests_properties(mpi_engine_${ranks}_ranks PROPERTIES TIMEOUT 900 PROCESSORS 2
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endforeach()

# Python end-to-end tests.
file(GLOB CRATER_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/py_*.py)
foreach(script ${CRATER_PY_TESTS})
  get_filename_component(name ${script} NAME_WE)
  crater_py_test(${name})
endforeach()

# The daemon's spec and study admission as a stdin filter, for the spec fuzzer (py_spec_fuzz).
add_executable(crater-spec-admit spec_admit_main.cpp)
target_link_libraries(crater-spec-admit PRIVATE craterd_core)
target_compile_options(crater-spec-admit PRIVATE ${CRATER_WARNINGS})

# Studies without a daemon: expansion, admission, the table's statistics.
crater_test(test_study_plan craterd_core)
# The scheduler's fair share between owners.
crater_test(test_fair_share craterd_core)
# The Slurm backend's parsers, command runner and time limits (no cluster needed).
crater_test(test_slurm_commands craterd_core)

# craterd over a loopback port with real crater-solve runs (issue 4). Tests with the Slurm
# launcher (named */slurm) need the cluster of deploy/slurm/start_cluster.sh: they take its
# lock and carry the label "slurm"; their 2-rank jobs fill the node's 2 cores, which CTest
# then gives to nothing else (PROCESSORS 2).
file(GLOB CRATER_SERVICE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_service_*.cpp)
foreach(source ${CRATER_SERVICE_TESTS})
  get_filename_component(name ${source} NAME_WE)
  crater_test_executable(${name} craterd_core)
  add_dependencies(${name} crater-solve craterd)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-*/slurm"
    PROPERTIES TIMEOUT 900)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "*/slurm"
    PROPERTIES TIMEOUT 900 RESOURCE_LOCK slurm_cluster LABELS slurm PROCESSORS 2)
endforeach()

# craterd under load (issue 32): hundreds of queued jobs and a study across a SIGKILL, 100
# watchers and 10 stalled ones. Label "load": `ctest -L load` runs them alone, `-LE load` leaves
# them out; CRATER_LOAD_JOBS, CRATER_LOAD_STUDY_MEMBERS and CRATER_LOAD_WATCHERS size them.
crater_test_executable(test_load_service craterd_core)
add_dependencies(test_load_service crater-solve craterd crater-study-pack)
gtest_discover_tests(test_load_service DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 2400 LABELS load PROCESSORS 2)
