#include "crater/io/hdf5_file.hpp"

#include <hdf5.h>

#include "crater/io/hdf5_error.hpp"

namespace crater::io {
namespace {

Hdf5Handle file_access() {
  Hdf5Handle fapl = checked_handle(H5Pcreate(H5P_FILE_ACCESS), H5Pclose,
                                   "cannot create a file-access property list");
  check_status(H5Pset_fapl_sec2(fapl.get()), "cannot select the serial file driver");
  // Closing the file closes whatever objects are still open in it, so nothing keeps a
  // removed temporary file alive.
  check_status(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "cannot set close degree");
  check_status(H5Pset_file_locking(fapl.get(), true, true), "cannot set file locking");
  return fapl;
}

}  // namespace

Hdf5Handle create_file(const std::filesystem::path& path, hsize_t userblock) {
  Hdf5Handle fapl = file_access();
  Hdf5Handle fcpl = checked_handle(H5Pcreate(H5P_FILE_CREATE), H5Pclose,
                                   "cannot create a file-creation property list");
  if (userblock > 0) {
    check_status(H5Pset_userblock(fcpl.get(), userblock), "cannot set the user block");
  }
  return checked_handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose,
                        "cannot create HDF5 file '" + path.string() + "'");
}

Hdf5Handle open_file_read_only(const std::filesystem::path& path) {
  Hdf5Handle fapl = file_access();
  return checked_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose,
                        "cannot open HDF5 file '" + path.string() + "'");
}

}  // namespace crater::io
