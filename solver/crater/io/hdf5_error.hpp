// HDF5 failures as C++ exceptions. HDF5 reports errors by return value and, by default,
// prints its whole error stack to stderr; the io code silences the printing while it works
// and throws std::runtime_error carrying the innermost HDF5 message instead.
#pragma once

#include <hdf5.h>

#include <string>
#include <string_view>

#include "crater/io/hdf5_handle.hpp"

namespace crater::io {

// Turns off HDF5's automatic error printing for its lifetime and restores the previous
// handler afterwards, so code outside crater's io keeps whatever the process configured.
class Hdf5ErrorSilencer {
 public:
  Hdf5ErrorSilencer();
  ~Hdf5ErrorSilencer();
  Hdf5ErrorSilencer(const Hdf5ErrorSilencer&) = delete;
  Hdf5ErrorSilencer& operator=(const Hdf5ErrorSilencer&) = delete;

 private:
  H5E_auto2_t saved_function_ = nullptr;
  void* saved_data_ = nullptr;
};

// The most specific message on HDF5's default error stack (empty if none); clears the stack.
std::string take_hdf5_error();

// Throws std::runtime_error("<context>: <HDF5 message>").
[[noreturn]] void throw_hdf5_error(std::string_view context);

// Returns a valid id or throws with the context.
hid_t check_id(hid_t id, std::string_view context);

// Throws with the context when an HDF5 call returned a negative status.
void check_status(herr_t status, std::string_view context);

// A checked id wrapped in its owner.
inline Hdf5Handle checked_handle(hid_t id, Hdf5Handle::Closer closer, std::string_view context) {
  return Hdf5Handle(check_id(id, context), closer);
}

// The HDF5 path of an open object, for messages ("/observables/height_map").
std::string object_path(hid_t object);

}  // namespace crater::io
