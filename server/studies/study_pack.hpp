// The file DownloadStudy streams, made by crater-study-pack (solver/apps/crater_study_pack.cpp)
// in its own process: craterd's threads never touch HDF5 (DESIGN.md).
#pragma once

#include <filesystem>
#include <string>

#include "crater/v1/study.pb.h"
#include "server/jobs/job_layout.hpp"

namespace craterd {

// Writes the study and its table beside layout.study_h5(study.id()) and runs the packer on
// them; false with *error (the packer's stderr) when it did not make the file.
bool PackStudy(const std::filesystem::path& packer, const JobLayout& layout,
               const crater::v1::Study& study, const crater::v1::StudyTable& table,
               std::string* error);

}  // namespace craterd
