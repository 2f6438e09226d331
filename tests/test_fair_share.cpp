// The scheduler's fair share between owners: a study's many queued members must not keep
// another user's single job waiting behind all of them.
#include <gtest/gtest.h>

#include "server/jobs/fair_share.hpp"

namespace craterd {
namespace {

std::vector<crater::v1::Job> Queue(const std::vector<std::string>& owners) {
  std::vector<crater::v1::Job> jobs;
  for (const auto& owner : owners) {
    jobs.emplace_back().set_owner(owner);
    jobs.back().set_id(owner + std::to_string(jobs.size()));
  }
  return jobs;
}

TEST(FairShare, AnotherOwnersJobGoesBeforeTheRestOfAStudy) {
  // Alice's study queued four members before Bob's single job; one of hers is running.
  const auto queued = Queue({"alice", "alice", "alice", "bob"});
  const auto order = FairShareOrder(queued, {{"alice", 1}}, {{"alice", 1}});
  EXPECT_EQ(order, (std::vector<std::size_t>{3, 0, 1, 2}));
}

TEST(FairShare, WithNothingRunningTheOwnerWhoWaitedLongestStarts) {
  const auto queued = Queue({"alice", "bob", "alice", "bob"});
  EXPECT_EQ(FairShareOrder(queued, {}, {{"alice", 7}, {"bob", 3}}),
            (std::vector<std::size_t>{1, 3, 0, 2}));
  EXPECT_EQ(FairShareOrder(queued, {}, {{"alice", 2}, {"bob", 3}}),
            (std::vector<std::size_t>{0, 2, 1, 3}));
}

TEST(FairShare, OneOwnerKeepsOldestFirst) {
  const auto queued = Queue({"carol", "carol", "carol"});
  EXPECT_EQ(FairShareOrder(queued, {{"carol", 2}}, {{"carol", 9}}),
            (std::vector<std::size_t>{0, 1, 2}));
}

}  // namespace
}  // namespace craterd
