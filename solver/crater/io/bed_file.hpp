// Prepared-bed files: everything needed to restart impacts from a settled bed exactly as if
// it had just been prepared (velocity Verlet needs the last forces and torques; the springs
// need every contact history). One HDF5 file per bed spec hash:
//
//   /                    format = "crater prepared bed", format_version = 1
//   /grains/             id, radius, mass, inverse_mass, inverse_inertia  [N]
//                        position, velocity, angular_velocity, force, torque  [N][3]
//                        {bottom,side,projectile}_history/{shear,rolling}  [N][3]
//   /contacts/           id_a, id_b [M], shear, rolling [M][3]
//   /container/          diameter, height
//   /bottom_height, /packing_fraction, /settled_time, /inserted_grains, /bed_spec_json
//
// Doubles are stored unconverted (IEEE little-endian), so a load returns bit-identical values.
#pragma once

#include <hdf5.h>

#include <filesystem>
#include <vector>

#include "crater/state/prepared_bed.hpp"

namespace crater::io {

inline constexpr int kPreparedBedFormatVersion = 1;

// Writes atomically ("<path>.tmp", renamed when complete). Throws std::runtime_error naming
// the file when the bed's arrays disagree in length or writing fails; leaves no file then.
void save_prepared_bed(const std::filesystem::path& path, const crater::PreparedBed& bed);

// Reads and validates (format and version, array lengths, finite values, positive radius and
// mass). Throws std::runtime_error naming the file and the offending dataset.
// Both use serial HDF5 file access (no MPI_Init needed) and must not run while another
// thread uses HDF5 (the parallel build is not thread-safe).
crater::PreparedBed load_prepared_bed(const std::filesystem::path& path);

// The /grains and /contacts groups of a bed file, which checkpoints (io/checkpoint_file.hpp)
// share; with `run_state` the grains' run-state fields (quiescence) are stored as well, under
// their names in particle_fields(). The readers validate as load_prepared_bed does.
void write_grains_group(hid_t file, const Particles& grains, bool run_state);
Particles read_grains_group(hid_t file, bool run_state);
void write_contacts_group(hid_t file, const std::vector<PairContactRecord>& contacts);
std::vector<PairContactRecord> read_contacts_group(hid_t file);

}  // namespace crater::io
