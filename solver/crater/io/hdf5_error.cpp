#include "crater/io/hdf5_error.hpp"

#include <stdexcept>
#include <string>

namespace crater::io {

Hdf5ErrorSilencer::Hdf5ErrorSilencer() {
  (void)H5Eget_auto2(H5E_DEFAULT, &saved_function_, &saved_data_);
  (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

Hdf5ErrorSilencer::~Hdf5ErrorSilencer() {
  (void)H5Eset_auto2(H5E_DEFAULT, saved_function_, saved_data_);
}

namespace {

// Walking upwards visits the most specific error first (where HDF5 detected it); that is the
// one that says "No such file or directory" or "truncated file" rather than "not a file".
herr_t keep_first_message(unsigned int n, const H5E_error2_t* error, void* client_data) {
  auto* message = static_cast<std::string*>(client_data);
  if (n == 0 && error != nullptr && error->desc != nullptr) *message = error->desc;
  return 0;
}

}  // namespace

std::string take_hdf5_error() {
  std::string message;
  (void)H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_first_message, &message);
  (void)H5Eclear2(H5E_DEFAULT);
  return message;
}

void throw_hdf5_error(std::string_view context) {
  const std::string detail = take_hdf5_error();
  std::string message(context);
  if (!detail.empty()) message += ": " + detail;
  throw std::runtime_error(message);
}

hid_t check_id(hid_t id, std::string_view context) {
  if (id < 0) throw_hdf5_error(context);
  return id;
}

void check_status(herr_t status, std::string_view context) {
  if (status < 0) throw_hdf5_error(context);
}

std::string object_path(hid_t object) {
  const ssize_t length = H5Iget_name(object, nullptr, 0);
  if (length <= 0) return "?";
  std::string name(static_cast<std::size_t>(length) + 1, '\0');
  (void)H5Iget_name(object, name.data(), name.size());
  name.resize(static_cast<std::size_t>(length));
  return name;
}

}  // namespace crater::io
