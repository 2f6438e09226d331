// Job identifiers. They name a directory under data_dir/jobs, so anything a client sends as a
// job id is checked against the one strict pattern before it reaches the filesystem or SQL.
#pragma once

#include <string>

namespace craterd {

// 16 random lowercase hex digits (64 bits from the OS's random device).
std::string NewJobId();

// True exactly for ids NewJobId can return: "../x", "a/b", upper case, or any other length
// are refused.
bool IsValidJobId(const std::string& id);

}  // namespace craterd
