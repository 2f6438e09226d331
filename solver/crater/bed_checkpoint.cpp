#include "crater/bed_checkpoint.hpp"

#include <stdexcept>

#include "crater/impact_checkpoint.hpp"
#include "crater/state_packing.hpp"

namespace crater {

namespace {

using state_packing::counter_fields;
using state_packing::Packer;
using state_packing::Unpacker;

// The stage goes as its number (an enum has no bytes of its own in the packers).
template <class Io>
void stage_field(Io& io, const BedStage& stage) {
  io(static_cast<std::int32_t>(stage));
}
void stage_field(Unpacker& io, BedStage& stage) {
  std::int32_t n = 0;
  io(n);
  if (n < 0 || n > static_cast<std::int32_t>(BedStage::stiffen_calm))
    throw std::runtime_error("an unknown bed preparation stage " + std::to_string(n));
  stage = static_cast<BedStage>(n);
}

template <class Io, class S>
void state_fields(Io& io, S& s) {
  io(s.engine_version), io(s.label.bed_hash), io(s.label.bed_file), io(s.label.bed_only);
  stage_field(io, s.stage);
  counter_fields(io, s.counters);
  io(s.bottom_height), io(s.inserted);
  io(s.settle_time), io(s.settled), io(s.trim_height), io(s.trimmed_grains), io(s.steps);
  io(s.wall_seconds), io(s.warnings);
  io(s.stage_start), io(s.calm_threshold), io(s.stage_end), io(s.stiffen_stage);
  io(s.soft_settled_time);
}

}  // namespace

const char* bed_stage_name(BedStage stage) {
  switch (stage) {
    case BedStage::settle:
      return "settle";
    case BedStage::relax:
      return "relax";
    case BedStage::trim_relax:
      return "trim_relax";
    case BedStage::stiffen:
      return "stiffen";
    case BedStage::stiffen_calm:
      return "stiffen_calm";
  }
  return "?";
}

std::vector<char> pack_bed_state(const BedRunState& state) {
  Packer p;
  state_fields(p, state);
  return std::move(p.bytes());
}

BedRunState unpack_bed_state(const std::vector<char>& bytes) {
  BedRunState state;
  Unpacker u(bytes);
  state_fields(u, state);
  if (!u.done()) throw std::runtime_error("the bed state has bytes beyond its last field");
  return state;
}

ImpactCheckpoint gather_bed_checkpoint(const Simulation& sim, const BedRunState& state,
                                       const std::string& spec_json) {
  ImpactCheckpoint c = gather_simulation_state(sim, spec_json);
  if (!sim.comm().is_root()) return c;
  c.phase = bed_stage_name(state.stage);
  // The stiffening runs in a simulation of its own, counted from 0: the file's step and time
  // are the whole preparation's, so that the names sort as the checkpoints were taken.
  if (state.stage == BedStage::stiffen || state.stage == BedStage::stiffen_calm) {
    c.step += state.steps;
    c.time += state.soft_settled_time;
  }
  c.run_state = pack_bed_state(state);
  return c;
}

}  // namespace crater
