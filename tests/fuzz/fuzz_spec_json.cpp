// libFuzzer harness on the spec's JSON adapter (issue 32): what craterd's AdmitSpec runs on a
// submitted spec_json, crater::scene_from_json then crater::resolve (and the bed hash of an
// admitted scene). A refusal is a SpecError; any other exception is what the daemon would
// answer INTERNAL, so it escapes and libFuzzer reports it, as it does crashes, leaks and the
// sanitizers' findings. Built by -DCRATER_FUZZ=ON with clang (deploy/fuzz.sh).
#include <google/protobuf/stubs/logging.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "crater/run_plan.hpp"
#include "crater/spec/spec_adapter.hpp"

// protobuf logs every string that is not UTF-8; the harness needs no such noise.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string json(reinterpret_cast<const char*>(data), size);
  try {
    const crater::RunPlan plan = crater::resolve(crater::scene_from_json(json));
    if (crater::bed_spec_hash(plan.scene).size() != 16) __builtin_trap();
  } catch (const crater::SpecError& e) {
    // A refusal must start with its field's path (or be a whole-text refusal, field "").
    const std::string what = e.what();
    if (!e.field().empty() && what.compare(0, e.field().size(), e.field()) != 0) __builtin_trap();
  }
  return 0;
}
