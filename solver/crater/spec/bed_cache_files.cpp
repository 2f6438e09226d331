#include "crater/spec/bed_cache_files.hpp"

#include <google/protobuf/util/json_util.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "crater/files/atomic_output.hpp"
#include "crater/files/file_sha256.hpp"
#include "crater/spec/bed_cache.hpp"
#include "crater/spec/spec_adapter.hpp"
#include "crater/v1/summary.pb.h"

namespace crater {
namespace fs = std::filesystem;

void write_bed_info(const fs::path& bed_path, const PreparedBed& whole, const SceneConfig& scene,
                    const std::string& sha256) {
  v1::BedInfo info;
  info.set_bed_hash(bed_spec_hash(scene));
  info.set_grains(static_cast<std::int32_t>(whole.grains.size()));
  info.set_inserted_grains(static_cast<std::int32_t>(whole.inserted_grains));
  info.set_packing_fraction(whole.packing_fraction);
  info.set_bed_height_m(-whole.bottom_height);
  info.set_container_diameter_m(whole.container.diameter);
  info.set_prepared_unix_time_s(
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count());
  info.set_bed_spec(whole.bed_spec_json);
  info.set_sha256(sha256);
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string json;
  if (!google::protobuf::util::MessageToJsonString(info, &json, options).ok()) {
    throw std::runtime_error("cannot describe the bed " + bed_path.string());
  }
  fs::path info_path = bed_path;
  info_path.replace_extension(".json");
  io::AtomicOutput out(info_path);
  {
    std::ofstream file(out.temporary_path());
    file << json;
    if (!file) throw std::runtime_error("cannot write " + out.temporary_path().string());
  }
  out.commit();
}

namespace {

// The checksum the bed's description recorded; "" when there is none to read.
std::string recorded_sha256(const fs::path& info_path) {
  std::ifstream file(info_path);
  if (!file) return "";
  std::ostringstream text;
  text << file.rdbuf();
  v1::BedInfo info;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;  // a newer solver may say more
  if (!google::protobuf::util::JsonStringToMessage(text.str(), &info, options).ok()) return "";
  return info.sha256();
}

}  // namespace

CachedBedCheck check_cached_bed(const fs::path& cache, const std::string& bed_hash) {
  const fs::path bed = cached_bed_file(cache, bed_hash);
  const std::string recorded = recorded_sha256(cached_bed_info_file(cache, bed_hash));
  if (recorded.empty()) {
    return {CachedBedState::kUnverified,
            "the prepared bed " + bed.string() +
                " has no recorded checksum (prepared before beds had one): used unverified"};
  }
  std::string actual;
  try {
    actual = io::file_sha256(bed);
  } catch (const std::exception& error) {
    return {CachedBedState::kDamaged,
            "the prepared bed " + bed.string() + " is unreadable: " + error.what()};
  }
  if (actual == recorded) return {CachedBedState::kVerified, ""};
  return {CachedBedState::kDamaged, "the prepared bed " + bed.string() +
                                        " is damaged: its SHA-256 is " + actual + ", " + recorded +
                                        " when it was prepared"};
}

fs::path set_aside_damaged_bed(const fs::path& cache, const std::string& bed_hash) {
  const fs::path info = cached_bed_info_file(cache, bed_hash);
  const fs::path bed = cached_bed_file(cache, bed_hash);
  const fs::path aside = bed.string() + ".damaged";
  std::error_code ignored;  // another solver may have moved them already
  fs::rename(info, info.string() + ".damaged", ignored);
  fs::rename(bed, aside, ignored);
  return aside;
}

bool cached_bed_usable(const fs::path& cache, const std::string& bed_hash, const Communicator& comm,
                       const BedAnnouncer& announce) {
  std::int64_t damaged = 0;
  if (comm.is_root()) {
    const CachedBedCheck check = check_cached_bed(cache, bed_hash);
    if (check.state == CachedBedState::kDamaged) {
      const fs::path aside = set_aside_damaged_bed(cache, bed_hash);
      announce(check.message + "; moved to " + aside.string() + ", preparing it again");
      damaged = 1;
    } else if (check.state == CachedBedState::kUnverified) {
      std::printf("warning: %s\n", check.message.c_str());
    }
  }
  comm.sum(&damaged, 1);  // every rank prepares the bed again, or none
  return damaged == 0;
}

}  // namespace crater
