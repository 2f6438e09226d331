#include "server/jobs/fair_share.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>

namespace craterd {

std::vector<std::size_t> FairShareOrder(const std::vector<crater::v1::Job>& queued,
                                        const std::map<std::string, int>& launched,
                                        const std::map<std::string, std::uint64_t>& last_start) {
  const auto count = [&](const std::string& owner) {
    const auto it = launched.find(owner);
    return it == launched.end() ? 0 : it->second;
  };
  const auto last = [&](const std::string& owner) {
    const auto it = last_start.find(owner);
    return it == last_start.end() ? std::uint64_t{0} : it->second;
  };
  std::vector<std::size_t> order(queued.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Stable, so that equal keys (the same owner) keep the queue's oldest-first order.
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const std::string& oa = queued[a].owner();
    const std::string& ob = queued[b].owner();
    return std::make_tuple(count(oa), last(oa)) < std::make_tuple(count(ob), last(ob));
  });
  return order;
}

}  // namespace craterd
