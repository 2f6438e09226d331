// What the engine needs from its parallel environment, and nothing more: reductions and the
// exchange of byte buffers with neighbouring ranks. The engine sees only this interface, so MPI
// stays out of the physics; SerialCommunicator is the one-rank case, MpiCommunicator
// (mpi_communicator.hpp, library crater_mpi) the Open MPI one.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace crater {

// One message of an exchange whose sizes both ends already know (the ghost refresh, whose plan
// fixes them): `send_bytes` from `send` go to rank `to`, `receive_bytes` from rank `from` land
// in `receive`. Either rank may be −1 (none). `tag` tells apart messages between the same ranks.
struct KnownSizeTransfer {
  const void* send = nullptr;
  std::size_t send_bytes = 0;
  int to = -1;
  void* receive = nullptr;
  std::size_t receive_bytes = 0;
  int from = -1;
  int tag = 0;
};

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;

  // In-place reductions over all ranks.
  virtual void sum(double* values, std::size_t count) const = 0;
  virtual void max(double* values, std::size_t count) const = 0;
  virtual void sum(std::int64_t* values, std::size_t count) const = 0;

  // Sends `outgoing` to rank `to` while receiving from rank `from` (either may be −1: none).
  virtual std::vector<char> send_receive(const std::vector<char>& outgoing, int to, int from) const = 0;

  // Runs the transfers together: every receive and send is posted before any is waited for, so
  // the messages of one stage cost one round trip, and no sizes are exchanged.
  virtual void exchange(const std::vector<KnownSizeTransfer>& transfers) const = 0;

  // Gathers every rank's bytes on rank 0 (others get an empty result), in rank order.
  virtual std::vector<std::vector<char>> gather(const std::vector<char>& mine) const = 0;

  double sum(double v) const { sum(&v, 1); return v; }
  double max(double v) const { max(&v, 1); return v; }
  std::int64_t sum(std::int64_t v) const { sum(&v, 1); return v; }
  bool is_root() const { return rank() == 0; }
};

class SerialCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(double*, std::size_t) const override {}
  void max(double*, std::size_t) const override {}
  void sum(std::int64_t*, std::size_t) const override {}
  std::vector<char> send_receive(const std::vector<char>& outgoing, int to, int from) const override {
    return (to == 0 && from == 0) ? outgoing : std::vector<char>{};
  }
  void exchange(const std::vector<KnownSizeTransfer>& transfers) const override {
    for (const KnownSizeTransfer& t : transfers) {
      if (t.to == 0 && t.from == 0) {
        std::memcpy(t.receive, t.send, std::min(t.send_bytes, t.receive_bytes));
      }
    }
  }
  std::vector<std::vector<char>> gather(const std::vector<char>& mine) const override { return {mine}; }
  using Communicator::max;
  using Communicator::sum;
};

// The communicator of a run that has not asked for another.
inline const Communicator& serial_communicator() {
  static const SerialCommunicator serial;
  return serial;
}

}  // namespace crater
