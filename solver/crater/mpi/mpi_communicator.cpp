#include "crater/mpi/mpi_communicator.hpp"

#include <cstdint>
#include <numeric>

namespace crater {

MpiSession::MpiSession(int* argc, char*** argv) { MPI_Init(argc, argv); }
MpiSession::~MpiSession() { MPI_Finalize(); }

MpiCommunicator::MpiCommunicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

void MpiCommunicator::sum(double* values, std::size_t count) const {
  MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(count), MPI_DOUBLE, MPI_SUM, comm_);
}

void MpiCommunicator::max(double* values, std::size_t count) const {
  MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(count), MPI_DOUBLE, MPI_MAX, comm_);
}

void MpiCommunicator::sum(std::int64_t* values, std::size_t count) const {
  MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(count), MPI_INT64_T, MPI_SUM, comm_);
}

// Sizes first, then the bytes; MPI_PROC_NULL stands for "no neighbour".
std::vector<char> MpiCommunicator::send_receive(const std::vector<char>& outgoing, int to,
                                                int from) const {
  const int dest = to < 0 ? MPI_PROC_NULL : to, source = from < 0 ? MPI_PROC_NULL : from;
  std::uint64_t send_size = outgoing.size(), receive_size = 0;
  MPI_Sendrecv(&send_size, 1, MPI_UINT64_T, dest, 0, &receive_size, 1, MPI_UINT64_T, source, 0,
               comm_, MPI_STATUS_IGNORE);
  std::vector<char> incoming(source == MPI_PROC_NULL ? 0 : receive_size);
  MPI_Sendrecv(outgoing.data(), static_cast<int>(send_size), MPI_BYTE, dest, 1, incoming.data(),
               static_cast<int>(incoming.size()), MPI_BYTE, source, 1, comm_, MPI_STATUS_IGNORE);
  return incoming;
}

void MpiCommunicator::exchange(const std::vector<KnownSizeTransfer>& transfers) const {
  // Tags 0 and 1 are send_receive's; these start above them.
  constexpr int kFirstTag = 16;
  std::vector<MPI_Request> requests;
  requests.reserve(2 * transfers.size());
  for (const KnownSizeTransfer& t : transfers) {
    if (t.from < 0) continue;
    requests.emplace_back();
    MPI_Irecv(t.receive, static_cast<int>(t.receive_bytes), MPI_BYTE, t.from, kFirstTag + t.tag,
              comm_, &requests.back());
  }
  for (const KnownSizeTransfer& t : transfers) {
    if (t.to < 0) continue;
    requests.emplace_back();
    MPI_Isend(t.send, static_cast<int>(t.send_bytes), MPI_BYTE, t.to, kFirstTag + t.tag, comm_,
              &requests.back());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
}

std::vector<std::vector<char>> MpiCommunicator::gather(const std::vector<char>& mine) const {
  const auto my_size = static_cast<std::int64_t>(mine.size());
  std::vector<std::int64_t> sizes(rank_ == 0 ? size_ : 0);
  MPI_Gather(&my_size, 1, MPI_INT64_T, sizes.data(), 1, MPI_INT64_T, 0, comm_);
  std::vector<int> counts, displacements;
  std::vector<char> all;
  if (rank_ == 0) {
    counts.assign(sizes.begin(), sizes.end());
    displacements.resize(size_);
    std::exclusive_scan(counts.begin(), counts.end(), displacements.begin(), 0);
    all.resize(static_cast<std::size_t>(std::accumulate(counts.begin(), counts.end(), 0)));
  }
  MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_BYTE, all.data(), counts.data(),
              displacements.data(), MPI_BYTE, 0, comm_);
  std::vector<std::vector<char>> parts;
  for (int r = 0; r < static_cast<int>(counts.size()); ++r) {
    parts.emplace_back(all.begin() + displacements[r], all.begin() + displacements[r] + counts[r]);
  }
  return parts;
}

}  // namespace crater
