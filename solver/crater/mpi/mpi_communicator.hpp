// The Open MPI communicator (library crater_mpi). MpiSession initialises MPI for the life of
// the program; a program started without mpirun runs as a single rank (MPI singleton).
#pragma once

#include <mpi.h>

#include "crater/parallel/communicator.hpp"

namespace crater {

class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

class MpiCommunicator final : public Communicator {
 public:
  explicit MpiCommunicator(MPI_Comm comm = MPI_COMM_WORLD);
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* values, std::size_t count) const override;
  void max(double* values, std::size_t count) const override;
  void sum(std::int64_t* values, std::size_t count) const override;
  std::vector<char> send_receive(const std::vector<char>& outgoing, int to,
                                 int from) const override;
  void exchange(const std::vector<KnownSizeTransfer>& transfers) const override;
  std::vector<std::vector<char>> gather(const std::vector<char>& mine) const override;
  using Communicator::max;
  using Communicator::sum;

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
};

}  // namespace crater
