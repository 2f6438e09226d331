// The per-grain field list (solver/crater/particles.hpp): every field, the quiescence state
// included, survives the byte packing used for migration between ranks and gathering on rank
// 0; copies, trimming and reordering carry every field; a bed file keeps the saved fields and
// starts the run-state fields awake.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <type_traits>

#include "crater/io/bed_file.hpp"
#include "crater/parallel/grain_packing.hpp"

namespace crater {
namespace {

// A distinct value per grain and field, so a field left out or swapped shows.
template <class T>
T value_for(std::size_t grain, int field) {
  const double s = 1.0 + static_cast<double>(grain) + 0.01 * field;
  if constexpr (std::is_same_v<T, Vec3>) {
    return Vec3(s, 2.0 * s, 3.0 * s);
  } else if constexpr (std::is_same_v<T, ContactHistory>) {
    return ContactHistory{Vec3(s, 0.0, -s), Vec3(0.0, s, 1.0)};
  } else {
    return static_cast<T>(grain + static_cast<std::size_t>(field) + 1);
  }
}

Particles filled_grains(std::size_t n) {
  Particles g;
  for (std::size_t i = 0; i < n; ++i) g.append_blank();
  int field = 0;
  for_each_particle_field([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::Value;
    for (std::size_t i = 0; i < n; ++i) (g.*f.member)[i] = value_for<T>(i, field);
    ++field;
  });
  return g;
}

template <class T>
bool same(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, ContactHistory>) {
    return a.shear == b.shear && a.rolling == b.rolling;
  } else {
    return a == b;
  }
}

// Grain `i` of `a` equals grain `j` of `b` in every field (run-state fields only if asked).
void expect_same_grain(const Particles& a, std::size_t i, const Particles& b, std::size_t j,
                       bool run_state = true) {
  for_each_particle_field([&](const auto& f) {
    if (!run_state && std::decay_t<decltype(f)>::life == FieldLife::kRunState) return;
    EXPECT_TRUE(same((a.*f.member)[i], (b.*f.member)[j])) << f.name;
  });
}

TEST(ParticleFields, PackingCarriesEveryFieldIncludingQuiescence) {
  const Particles g = filled_grains(3);
  ASSERT_NE(g.asleep[1], 0);
  ASSERT_NE(g.quiet_steps[1], 0);
  ByteWriter w;
  for (std::size_t i = 0; i < g.size(); ++i) pack_grain(w, g, i);
  Particles out;
  ByteReader r(w.bytes());
  while (!r.done()) unpack_grain(r, out);
  ASSERT_EQ(out.size(), g.size());
  for (std::size_t i = 0; i < g.size(); ++i) expect_same_grain(g, i, out, i);
}

TEST(ParticleFields, KeepAndPermuteCarryEveryField) {
  const Particles g = filled_grains(4);
  Particles kept = g;
  kept.keep_if({true, false, true, true});
  ASSERT_EQ(kept.size(), 3u);
  expect_same_grain(g, 2, kept, 1);
  Particles sorted = g;
  sorted.permute({3, 0, 2, 1});
  expect_same_grain(g, 3, sorted, 0);
  expect_same_grain(g, 1, sorted, 3);
}

TEST(ParticleFields, WakeAllZeroesOnlyTheRunState) {
  Particles g = filled_grains(2);
  const Particles before = g;
  g.wake_all();
  for (std::size_t i = 0; i < g.size(); ++i) {
    expect_same_grain(before, i, g, i, false);
    EXPECT_EQ(g.asleep[i], 0);
    EXPECT_EQ(g.quiet_steps[i], 0);
    EXPECT_TRUE(g.frozen_force[i].isZero(0.0));
    EXPECT_TRUE(g.frozen_torque[i].isZero(0.0));
  }
}

TEST(ParticleFields, BedFileKeepsSavedFieldsAndStartsAwake) {
  PreparedBed bed;
  bed.grains = filled_grains(3);
  bed.container = {0.05, 0.1};
  const auto path = std::filesystem::temp_directory_path() / "crater_particle_fields_bed.h5";
  io::save_prepared_bed(path, bed);
  const PreparedBed back = io::load_prepared_bed(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.grains.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    expect_same_grain(bed.grains, i, back.grains, i, false);
    EXPECT_EQ(back.grains.asleep[i], 0);
    EXPECT_EQ(back.grains.quiet_steps[i], 0);
  }
}

}  // namespace
}  // namespace crater
