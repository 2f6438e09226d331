// `crater study ...`: the command-line side of crater.v1.StudyService.
//   study submit STUDY.json [--request-id ID] [--watch]   expand, validate and queue a study
//   study watch STUDY     follow it live: members' state changes, rows as they land, counts
//   study get STUDY [--json]   its state, counts and members
//   study list            your studies, newest first
//   study cancel STUDY    cancel every member still queued or running
//   study table STUDY [--csv] [--points]   the runs (or, with --points, the aggregated rows)
//   study fetch STUDY [-o FILE]   one HDF5 file: the table and every member's projectile series
// Exit codes as crater's: 0 ok, 2 usage, 3 invalid input, 4 not authenticated, 5 no such study,
// 6 not allowed, 7 server unreachable, 8 the study FAILED, 9 it was CANCELLED, 1 other.
#pragma once

#include <grpcpp/channel.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command_args.hpp"

namespace crater_cli {

struct StudyCommand {
  std::string name;  // "submit", "watch", ...
  CommandArgs args;
};

// The study commands, in the order `crater study --help` lists them.
const std::vector<CommandSpec>& study_commands();
// words: what follows "study". std::nullopt after printing help; throws CliError{2, ...} with
// the usage for no command, an unknown one, or a word the command does not know.
std::optional<StudyCommand> parse_study_command(const std::vector<std::string>& words);
// Prints errors itself ("crater: ...") and returns the exit code.
int run_study_command(const StudyCommand& command, const std::shared_ptr<grpc::Channel>& channel,
                      const std::string& token);

}  // namespace crater_cli
