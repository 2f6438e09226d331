// The contact records' lookup table (pair_record_index.hpp) answers as a map keyed by the
// unordered id pair would: every record found from either id order, the first of duplicates,
// nothing for pairs without a record (checked against std::map on 10⁵ random pairs).
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <utility>

#include "crater/neighbor/pair_record_index.hpp"

namespace crater {
namespace {

PairContactRecord record(std::int64_t a, std::int64_t b, double tag) {
  PairContactRecord r;
  r.id_a = a;
  r.id_b = b;
  r.history.shear = Vec3(tag, 0.0, 0.0);
  return r;
}

TEST(PairRecordIndex, FindsEachPairFromEitherSideAndKeepsTheFirstDuplicate) {
  const std::vector<PairContactRecord> records = {record(0, 1, 1.0), record(7, 3, 2.0),
                                                  record(3, 7, 3.0), record(5, 900000, 4.0)};
  const PairRecordIndex index(records);
  ASSERT_NE(index.find(1, 0), nullptr);
  EXPECT_EQ(index.find(1, 0)->history.shear.x(), 1.0);
  EXPECT_EQ(index.find(3, 7)->history.shear.x(), 2.0);  // (7, 3) came first
  EXPECT_EQ(index.find(900000, 5)->history.shear.x(), 4.0);
  EXPECT_EQ(index.find(0, 3), nullptr);
  EXPECT_EQ(index.find(1, 2), nullptr);
  EXPECT_EQ(PairRecordIndex({}).find(0, 1), nullptr);
}

TEST(PairRecordIndex, AgreesWithAnOrderedMapOnManyRandomPairs) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::int64_t> id(0, 3000);
  std::vector<PairContactRecord> records;
  std::map<std::pair<std::int64_t, std::int64_t>, double> expected;
  for (int r = 0; r < 100000; ++r) {
    std::int64_t a = id(rng), b = id(rng);
    if (a == b) continue;
    records.push_back(record(a, b, r));
    expected.emplace(std::minmax(a, b), r);  // the first record of a pair is the one kept
  }
  const PairRecordIndex index(records);
  for (int q = 0; q < 200000; ++q) {
    const std::int64_t a = id(rng), b = id(rng);
    if (a == b) continue;
    const auto want = expected.find(std::minmax(a, b));
    const PairContactRecord* got = index.find(a, b);
    if (want == expected.end()) {
      EXPECT_EQ(got, nullptr) << a << " " << b;
    } else {
      ASSERT_NE(got, nullptr) << a << " " << b;
      EXPECT_EQ(got->history.shear.x(), want->second);
    }
  }
}

}  // namespace
}  // namespace crater
