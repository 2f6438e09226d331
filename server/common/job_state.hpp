// Whether a job (or a study, which reuses JobState) has ended: the one definition every part of
// craterd asks.
#pragma once

#include "crater/v1/events.pb.h"

namespace craterd {

inline bool Ended(crater::v1::JobState s) {
  return s == crater::v1::SUCCEEDED || s == crater::v1::FAILED || s == crater::v1::CANCELLED;
}

}  // namespace craterd
