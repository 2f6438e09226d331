// Opening and creating HDF5 files with crater's file-access settings: the default serial
// (sec2) driver even though the library is the parallel build (only rank 0 writes results,
// and no MPI_Init is needed for it), strong close semantics, and file locking that is
// skipped where the file system does not support it (NFS, some container mounts).
#pragma once

#include <hdf5.h>

#include <filesystem>

#include "crater/io/hdf5_handle.hpp"

namespace crater::io {

// Creates (truncates) a file for writing; HDF5 skips the first `userblock` bytes (0, or a
// power of two from 512), which the caller may fill after closing the file.
Hdf5Handle create_file(const std::filesystem::path& path, hsize_t userblock = 0);

// Opens an existing file read-only.
Hdf5Handle open_file_read_only(const std::filesystem::path& path);

}  // namespace crater::io
