#include "server/config/config.hpp"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include <cctype>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace craterd {
namespace {

namespace fs = std::filesystem;

// Collects protobuf's parse errors so that the message says line and column.
class ErrorCollector : public google::protobuf::io::ErrorCollector {
 public:
  void AddError(int line, int column, const std::string& message) override {
    if (text_.empty())
      text_ = std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

std::string Resolve(const std::string& path, const fs::path& base_dir) {
  if (path.empty()) return path;
  const fs::path p(path);
  return (p.is_absolute() ? p : base_dir / p).lexically_normal().string();
}

void FillSlurmDefaults(crater::server::Config& c, const fs::path& base_dir) {
  if (c.launcher().empty()) c.set_launcher("local");
  auto& s = *c.mutable_slurm();
  if (s.time_limit_minutes() == 0) s.set_time_limit_minutes(60);
  if (s.max_time_limit_minutes() == 0) s.set_max_time_limit_minutes(24 * 60);
  if (s.srun_options().empty()) s.add_srun_options("--mpi=pmix");
  if (s.poll_seconds() == 0) s.set_poll_seconds(1);
  if (s.warning_seconds() == 0) s.set_warning_seconds(300);
  s.set_bin_dir(Resolve(s.bin_dir(), base_dir));
}

void FillDashboardDefaults(crater::server::Config& c, const fs::path& base_dir,
                           const fs::path& exe_dir) {
  auto& d = *c.mutable_dashboard();
  d.set_static_dir(
      d.static_dir().empty()
          ? (exe_dir / ".." / "share" / "crater" / "dashboard").lexically_normal().string()
          : Resolve(d.static_dir(), base_dir));
  d.set_chart_js(d.chart_js().empty() ? "/usr/share/javascript/chart.js/chart.min.js"
                                      : Resolve(d.chart_js(), base_dir));
  if (d.max_event_streams() == 0) d.set_max_event_streams(32);
  if (d.session_hours() == 0) d.set_session_hours(12);
}

void FillDefaults(crater::server::Config& c, const fs::path& base_dir, const fs::path& exe_dir) {
  if (c.listen_address().empty()) c.set_listen_address("127.0.0.1:50151");
  if (c.data_dir().empty()) throw ConfigError("data_dir: required");
  c.set_data_dir(Resolve(c.data_dir(), base_dir));
  if (c.ranks_per_job() == 0) c.set_ranks_per_job(1);
  if (c.max_concurrent_jobs() == 0) c.set_max_concurrent_jobs(1);
  if (c.max_resumes() == 0) c.set_max_resumes(3);
  if (c.min_free_disk_mb() == 0) c.set_min_free_disk_mb(64);
  if (c.disk_reserve_mb() == 0) c.set_disk_reserve_mb(8);
  if (c.solver_path().empty()) {
    // The build tree's build/solver/, else beside craterd (an installed bin/), so that the
    // example config works unchanged in both layouts.
    const fs::path built = (exe_dir / ".." / "solver" / "crater-solve").lexically_normal();
    const fs::path beside = exe_dir / "crater-solve";
    c.set_solver_path((!fs::exists(built) && fs::exists(beside) ? beside : built).string());
  } else {
    c.set_solver_path(Resolve(c.solver_path(), base_dir));
  }
  if (c.mpirun_path().empty()) c.set_mpirun_path("mpirun");
  if (c.heartbeat_seconds() == 0) c.set_heartbeat_seconds(10);
  if (c.cancel_grace_seconds() == 0) c.set_cancel_grace_seconds(10);
  c.set_bed_cache_dir(c.bed_cache_dir().empty() ? (fs::path(c.data_dir()) / "beds").string()
                                                : Resolve(c.bed_cache_dir(), base_dir));
  if (c.log_file().empty()) {
    c.set_log_file((fs::path(c.data_dir()) / "craterd.jsonl").string());
  } else if (c.log_file() != "-") {
    c.set_log_file(Resolve(c.log_file(), base_dir));
  }
  if (c.max_spec_bytes() == 0) c.set_max_spec_bytes(256 * 1024);
  if (c.default_max_active_jobs() == 0) c.set_default_max_active_jobs(10);
  if (c.default_max_grains_per_job() == 0) c.set_default_max_grains_per_job(2'000'000);
  if (c.default_max_submissions_per_minute() == 0) c.set_default_max_submissions_per_minute(30);
  if (c.default_max_study_members() == 0) c.set_default_max_study_members(200);
  if (c.default_max_study_grain_steps() == 0) c.set_default_max_study_grain_steps(1e13);
  FillSlurmDefaults(c, base_dir);
  FillDashboardDefaults(c, base_dir, exe_dir);
  if (c.has_tls()) {
    c.mutable_tls()->set_cert_file(Resolve(c.tls().cert_file(), base_dir));
    c.mutable_tls()->set_key_file(Resolve(c.tls().key_file(), base_dir));
  }
  for (auto& user : *c.mutable_users()) {
    if (user.max_active_jobs() == 0) user.set_max_active_jobs(c.default_max_active_jobs());
    if (user.max_grains_per_job() == 0) user.set_max_grains_per_job(c.default_max_grains_per_job());
    if (user.max_submissions_per_minute() == 0) {
      user.set_max_submissions_per_minute(c.default_max_submissions_per_minute());
    }
    if (user.max_study_members() == 0) user.set_max_study_members(c.default_max_study_members());
    if (user.max_study_grain_steps() == 0)
      user.set_max_study_grain_steps(c.default_max_study_grain_steps());
  }
}

void Require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw ConfigError(field + ": " + rule);
}

// The example config's "change-me-..." tokens pass the length check; a daemon started with
// them unchanged would let anyone who read the example in.
bool IsPlaceholderToken(std::string token) {
  for (char& ch : token) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (const char* word : {"change-me", "changeme", "change_me", "replace-me", "placeholder"}) {
    if (token.find(word) != std::string::npos) return true;
  }
  return false;
}

void CheckUsers(const crater::server::Config& c) {
  static const std::regex kName("[A-Za-z0-9._-]{1,64}");
  std::set<std::string> names;
  std::set<std::string> tokens;
  for (int i = 0; i < c.users_size(); ++i) {
    const auto& u = c.users(i);
    const std::string field = "users[" + std::to_string(i) + "]";
    Require(std::regex_match(u.name(), kName), field + ".name", "must match [A-Za-z0-9._-]{1,64}");
    Require(names.insert(u.name()).second, field + ".name", "duplicate user " + u.name());
    Require(u.token().size() >= 16, field + ".token", "must be at least 16 characters");
    Require(!IsPlaceholderToken(u.token()), field + ".token",
            "is a placeholder (\"" + u.token().substr(0, 10) +
                "...\"); generate a token with `openssl rand -hex 24`");
    Require(tokens.insert(u.token()).second, field + ".token", "duplicate token");
    Require(u.max_active_jobs() > 0, field + ".max_active_jobs", "must be positive");
    Require(u.max_grains_per_job() > 0, field + ".max_grains_per_job", "must be positive");
    Require(u.max_submissions_per_minute() > 0, field + ".max_submissions_per_minute",
            "must be positive");
    Require(u.max_study_members() > 0, field + ".max_study_members", "must be positive");
    Require(u.max_study_grain_steps() > 0, field + ".max_study_grain_steps", "must be positive");
  }
  Require(!names.empty(), "users", "at least one user is required");
}

void Check(const crater::server::Config& c) {
  Require(c.ranks_per_job() > 0, "ranks_per_job", "must be positive");
  Require(c.max_concurrent_jobs() > 0, "max_concurrent_jobs", "must be positive");
  Require(c.max_resumes() > 0, "max_resumes", "must be positive");
  Require(c.min_free_disk_mb() > 0, "min_free_disk_mb", "must be positive");
  Require(c.disk_reserve_mb() > 0, "disk_reserve_mb", "must be positive");
  Require(c.heartbeat_seconds() > 0, "heartbeat_seconds", "must be positive");
  Require(c.cancel_grace_seconds() > 0, "cancel_grace_seconds", "must be positive");
  Require(c.max_spec_bytes() > 0, "max_spec_bytes", "must be positive");
  Require(c.launcher() == "local" || c.launcher() == "slurm", "launcher",
          "must be \"local\" or \"slurm\"");
  const auto& s = c.slurm();
  Require(s.time_limit_minutes() > 0, "slurm.time_limit_minutes", "must be positive");
  Require(s.max_time_limit_minutes() >= s.time_limit_minutes(), "slurm.max_time_limit_minutes",
          "must be at least slurm.time_limit_minutes");
  Require(s.particle_steps_per_second() >= 0, "slurm.particle_steps_per_second",
          "must not be negative");
  Require(s.poll_seconds() > 0, "slurm.poll_seconds", "must be positive");
  Require(s.warning_seconds() > 0, "slurm.warning_seconds", "must be positive");
  const auto& d = c.dashboard();
  Require(d.max_event_streams() > 0, "dashboard.max_event_streams", "must be positive");
  Require(d.events_per_stream() >= 0, "dashboard.events_per_stream", "must not be negative");
  Require(d.session_hours() > 0, "dashboard.session_hours", "must be positive");
  if (c.has_tls()) {
    Require(!c.tls().cert_file().empty(), "tls.cert_file", "required with tls");
    Require(!c.tls().key_file().empty(), "tls.key_file", "required with tls");
  }
  CheckUsers(c);
}

}  // namespace

crater::server::Config ParseConfig(const std::string& text, const fs::path& base_dir,
                                   const fs::path& executable_dir) {
  crater::server::Config config;
  ErrorCollector errors;
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &config)) throw ConfigError(errors.text());
  FillDefaults(config, base_dir, executable_dir);
  Check(config);
  return config;
}

crater::server::Config LoadConfigFile(const fs::path& path, const fs::path& executable_dir) {
  std::ifstream file(path);
  if (!file) throw ConfigError("cannot read " + path.string());
  std::ostringstream text;
  text << file.rdbuf();
  try {
    return ParseConfig(text.str(), fs::absolute(path).parent_path(), executable_dir);
  } catch (const ConfigError& e) {
    throw ConfigError(path.string() + ":" + e.what());
  }
}

}  // namespace craterd
