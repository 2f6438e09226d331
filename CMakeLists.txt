cmake_minimum_required(VERSION 3.25)
project(crater VERSION 0.4.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Installed binaries keep the run paths of the libraries they link (parallel HDF5 lives outside
# the default library path).
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# No errno from math functions: std::sqrt then compiles to the bare instruction instead of the
# instruction plus a test and a call into libm for negative arguments (ten of them in the pair
# loop). Results are bit-identical: sqrt is correctly rounded either way, nothing reads errno.
add_compile_options(-fno-math-errno)
# Tuning for the build machine's CPU: about 10 % faster here, but the binaries then run only on
# CPUs with the same instruction set, so it is off by default (turn it on when building on the
# cluster nodes that run the solver).
option(CRATER_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
if(CRATER_NATIVE)
  add_compile_options(-march=native)
endif()

# Warnings on and clean for our own code (third-party headers are included as SYSTEM).
set(CRATER_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(Protobuf REQUIRED)
find_package(MPI REQUIRED COMPONENTS C CXX)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "crater needs the parallel (Open MPI) HDF5 build: install libhdf5-openmpi-dev")
endif()

# libFuzzer harnesses (tests/fuzz, deploy/fuzz.sh): clang only, every target built with
# AddressSanitizer and UBSan. Off by default; the default (gcc) build does not change.
option(CRATER_FUZZ "Build the libFuzzer harnesses with ASan and UBSan (needs clang)" OFF)
if(CRATER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CRATER_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

enable_testing()

add_subdirectory(proto)
add_subdirectory(solver)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(tests)
if(CRATER_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
