// A study's view from its members: the counters of Study, and the table of GetStudyTable (one
// row per run; per point, mean, sample standard deviation, standard error and n of every
// numeric RunSummary field over the point's SUCCEEDED runs).
#pragma once

#include <vector>

#include "crater/v1/study.pb.h"
#include "server/store/study_store.hpp"

namespace craterd {

void FillMemberCounts(const std::vector<MemberRecord>& members, crater::v1::Study& study);

crater::v1::StudyTable BuildStudyTable(const crater::v1::Study& study,
                                       const std::vector<MemberRecord>& members);

// The numeric (double and int32) singular fields of RunSummary, in declaration order.
std::vector<std::string> ObservableNames();

}  // namespace craterd
