#include "server/jobs/bed_catalog.hpp"

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "crater/spec/bed_cache.hpp"
#include "crater/v1/summary.pb.h"
#include "server/jobs/job_id.hpp"

namespace craterd {
namespace fs = std::filesystem;

std::optional<crater::v1::Bed> ReadBedSidecar(const fs::path& sidecar) {
  const std::string hash = sidecar.stem().string();
  // A bed hash has the shape of a job id: 16 lowercase hex digits.
  std::error_code error;
  if (!IsValidJobId(hash) ||
      !fs::is_regular_file(crater::cached_bed_file(sidecar.parent_path(), hash), error)) {
    return std::nullopt;
  }
  std::ifstream file(sidecar);
  std::ostringstream text;
  text << file.rdbuf();
  crater::v1::BedInfo info;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;  // a newer solver may say more
  if (!file || !google::protobuf::util::JsonStringToMessage(text.str(), &info, options).ok())
    return std::nullopt;
  if (info.bed_hash() != hash || info.grains() <= 0 ||
      !std::isfinite(info.prepared_unix_time_s()) || info.prepared_unix_time_s() < 0) {
    return std::nullopt;
  }
  crater::v1::Bed bed;
  bed.set_bed_hash(hash);
  bed.set_grains(info.grains());
  bed.set_inserted_grains(info.inserted_grains());
  bed.set_packing_fraction(info.packing_fraction());
  bed.set_bed_height_m(info.bed_height_m());
  bed.set_container_diameter_m(info.container_diameter_m());
  *bed.mutable_prepared_time() = google::protobuf::util::TimeUtil::NanosecondsToTimestamp(
      static_cast<std::int64_t>(info.prepared_unix_time_s() * 1e9));
  bed.set_bed_spec_json(info.bed_spec());
  bed.set_sha256(info.sha256());
  return bed;
}

std::vector<crater::v1::Bed> ListPreparedBeds(const fs::path& bed_cache) {
  std::vector<crater::v1::Bed> beds;
  std::error_code error;
  for (fs::directory_iterator it(bed_cache, error), end; !error && it != end; it.increment(error)) {
    if (it->path().extension() != ".json") continue;
    if (auto bed = ReadBedSidecar(it->path())) beds.push_back(std::move(*bed));
  }
  std::sort(beds.begin(), beds.end(), [](const crater::v1::Bed& a, const crater::v1::Bed& b) {
    const auto ta = google::protobuf::util::TimeUtil::TimestampToNanoseconds(a.prepared_time());
    const auto tb = google::protobuf::util::TimeUtil::TimestampToNanoseconds(b.prepared_time());
    return ta != tb ? ta > tb : a.bed_hash() < b.bed_hash();
  });
  return beds;
}

}  // namespace craterd
