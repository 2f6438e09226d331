#include "crater/parallel/bed_distribution.hpp"

#include <algorithm>
#include <numeric>
#include <unordered_set>

#include "crater/neighbor/pair_record_index.hpp"
#include "crater/parallel/grain_packing.hpp"

namespace crater {

namespace {

PreparedBed metadata_of(const PreparedBed& bed) {
  PreparedBed meta;
  meta.container = bed.container;
  meta.bottom_height = bed.bottom_height;
  meta.packing_fraction = bed.packing_fraction;
  meta.settled_time = bed.settled_time;
  meta.inserted_grains = bed.inserted_grains;
  meta.bed_spec_json = bed.bed_spec_json;
  meta.grain_youngs_modulus = bed.grain_youngs_modulus;
  meta.contact_law = bed.contact_law;
  return meta;
}

Particles sorted_by_id(const Particles& g) {
  std::vector<std::size_t> order(g.owned());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return g.id[a] < g.id[b]; });
  Particles sorted;
  sorted.reserve(order.size());
  for (std::size_t i : order) sorted.append_from(g, i);
  return sorted;
}

}  // namespace

PreparedBed select_owned(const PreparedBed& whole, const DomainDecomposition& domain) {
  PreparedBed part = metadata_of(whole);
  std::unordered_set<std::int64_t> mine;
  for (std::size_t i = 0; i < whole.grains.owned(); ++i) {
    if (!domain.owns(whole.grains.position[i])) continue;
    part.grains.append_from(whole.grains, i);
    mine.insert(whole.grains.id[i]);
  }
  for (const auto& r : whole.contacts) {
    if (mine.count(r.id_a) || mine.count(r.id_b)) part.contacts.push_back(r);
  }
  return part;
}

PreparedBed gather_bed(const Communicator& comm, const PreparedBed& part) {
  ByteWriter w;
  w.put(static_cast<std::uint64_t>(part.grains.owned()));
  for (std::size_t i = 0; i < part.grains.owned(); ++i) pack_grain(w, part.grains, i);
  w.put(static_cast<std::uint64_t>(part.contacts.size()));
  for (const auto& r : part.contacts) pack_record(w, r);
  const std::vector<std::vector<char>> parts = comm.gather(w.bytes());
  PreparedBed whole = metadata_of(part);
  if (!comm.is_root()) return whole;
  Particles all;
  std::vector<PairContactRecord> records;
  for (const auto& bytes : parts) {
    ByteReader r(bytes);
    const auto grains = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < grains; ++k) unpack_grain(r, all);
    const auto count = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < count; ++k) records.push_back(unpack_record(r));
  }
  whole.grains = sorted_by_id(all);
  // A pair across a rank boundary is held by both ranks (the same history): keep it once.
  std::sort(records.begin(), records.end(),
            [](const PairContactRecord& a, const PairContactRecord& b) {
              return pair_key(a.id_a, a.id_b) < pair_key(b.id_a, b.id_b);
            });
  records.erase(std::unique(records.begin(), records.end(),
                            [](const PairContactRecord& a, const PairContactRecord& b) {
                              return a.id_a == b.id_a && a.id_b == b.id_b;
                            }),
                records.end());
  whole.contacts = std::move(records);
  return whole;
}

ParticleSnapshot gather_snapshot(const Communicator& comm, const Particles& grains,
                                 std::int64_t step, double time) {
  ParticleSnapshot snap;
  snap.step = step;
  snap.time = time;
  if (comm.size() == 1) {
    const Particles sorted = sorted_by_id(grains);
    snap.id = sorted.id;
    snap.position = sorted.position;
    snap.velocity = sorted.velocity;
    snap.radius = sorted.radius;
    return snap;
  }
  PreparedBed part;
  for (std::size_t i = 0; i < grains.owned(); ++i) part.grains.append_from(grains, i);
  const PreparedBed whole = gather_bed(comm, part);
  snap.id = whole.grains.id;
  snap.position = whole.grains.position;
  snap.velocity = whole.grains.velocity;
  snap.radius = whole.grains.radius;
  return snap;
}

}  // namespace crater
