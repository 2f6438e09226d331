// Opening and creating HDF5 files with crater's file-access settings: the default serial
// (sec2) driver even though the library is the parallel build (only rank 0 writes results,
// and no MPI_Init is needed for it), strong close semantics, and file locking that is
// skipped where the file system does not support it (NFS, some container mounts).
#pragma once

#include <filesystem>

#include "crater/io/hdf5_handle.hpp"

namespace crater::io {

// Creates (truncates) a file for writing.
Hdf5Handle create_file(const std::filesystem::path& path);

// Opens an existing file read-only.
Hdf5Handle open_file_read_only(const std::filesystem::path& path);

}  // namespace crater::io
