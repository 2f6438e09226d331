// The Slurm backend's pure parts, on output captured from Slurm 22.05.8 (Debian's slurm-wlm)
// on the single-node test cluster of deploy/slurm/start_cluster.sh; the command runner on
// ordinary programs; the time-limit estimate; how a batch system's verdict settles a job.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "crater/spec/event_log.hpp"
#include "server/jobs/job_outcome.hpp"
#include "server/launch/job_cost.hpp"
#include "server/launch/slurm_commands.hpp"
#include "server/launch/slurm_launcher.hpp"

namespace {

namespace fs = std::filesystem;
using namespace craterd;

// squeue -h -t all -O kSqueueFormat, twice: while job 3 waited for job 2, and after scancel 2
// (job 1 had been requeued once).
constexpr const char* kSqueue = R"(1|FAILED|NonZeroExitCode|1|crater-t1|
3|PENDING|Resources|0|crater-t3|
2|RUNNING|None|0|crater-t2|
2|CANCELLED|None|0|crater-t2|
3|COMPLETED|None|0|crater-t3|
1|FAILED|NonZeroExitCode|1|crater-t1|
)";

// scontrol -o show job ID of a job whose tasks exited 3 (its Command holds spaces, ';' and '$').
constexpr const char* kFailed =
    R"(JobId=1 JobName=crater-t1 UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=4294901759 Nice=0 Account=(null) QOS=(null) JobState=FAILED Reason=NonZeroExitCode Dependency=(null) Requeue=0 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=3:0 RunTime=00:00:01 TimeLimit=00:01:00 TimeMin=N/A SubmitTime=2026-12-12T13:42:33 EligibleTime=2026-12-12T13:42:33 AccrueTime=2026-12-12T13:42:33 StartTime=2026-12-12T13:42:33 EndTime=2026-12-12T13:42:34 Deadline=N/A SuspendTime=None SecsPreSuspend=0 LastSchedEval=2026-12-12T13:42:33 Scheduler=Main Partition=crater AllocNode:Sid=localhost:14654 ReqNodeList=(null) ExcNodeList=(null) NodeList=node1 BatchHost=node1 NumNodes=1 NumCPUs=2 NumTasks=2 CPUs/Task=1 ReqB:S:C:T=0:0:*:* TRES=cpu=2,node=1,billing=2 Socks/Node=* NtasksPerN:B:S:C=0:0:*:* CoreSpec=* MinCPUsNode=1 MinMemoryNode=0 MinTmpDiskNode=0 Features=(null) DelayBoot=00:00:00 OverSubscribe=OK Contiguous=0 Licenses=(null) Network=(null) Command=/shared/crater/jobs/t/s.sh -- sh -c echo hi $SLURM_PROCID; exit 3 WorkDir=/shared/crater/jobs/t StdErr=/shared/crater/jobs/t/err StdIn=/dev/null StdOut=/shared/crater/jobs/t/out Power= 
)";
constexpr const char* kPending =
    R"(JobId=3 JobName=crater-t3 UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=4294901757 Nice=0 Account=(null) QOS=(null) JobState=PENDING Reason=Resources Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:0 RunTime=00:00:00 TimeLimit=00:01:00 TimeMin=N/A SubmitTime=2026-12-12T13:42:41 EligibleTime=2026-12-12T13:42:41 AccrueTime=2026-12-12T13:42:41 StartTime=Unknown EndTime=Unknown Deadline=N/A SuspendTime=None SecsPreSuspend=0 LastSchedEval=2026-12-12T13:42:41 Scheduler=Main Partition=crater AllocNode:Sid=localhost:14654 ReqNodeList=(null) ExcNodeList=(null) NodeList= NumNodes=1 NumCPUs=2 NumTasks=2 CPUs/Task=1 ReqB:S:C:T=0:0:*:* TRES=cpu=2,mem=21694M,node=1,billing=2 Socks/Node=* NtasksPerN:B:S:C=0:0:*:* CoreSpec=* MinCPUsNode=1 MinMemoryNode=0 MinTmpDiskNode=0 Features=(null) DelayBoot=00:00:00 OverSubscribe=OK Contiguous=0 Licenses=(null) Network=(null) Command=/shared/crater/jobs/t/s.sh sleep 1 WorkDir=/shared/crater/jobs/t StdErr=/shared/crater/jobs/t/out3 StdIn=/dev/null StdOut=/shared/crater/jobs/t/out3 Power= 
)";
constexpr const char* kTimeout =
    R"(JobId=5 JobName=crater-t5 UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=4294901755 Nice=0 Account=(null) QOS=(null) JobState=TIMEOUT Reason=TimeLimit Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:15 RunTime=00:01:05 TimeLimit=00:01:00 TimeMin=N/A SubmitTime=2026-12-12T13:47:24 EligibleTime=2026-12-12T13:47:24 AccrueTime=2026-12-12T13:47:24 StartTime=2026-12-12T13:47:24 EndTime=2026-12-12T13:48:29 Deadline=N/A SuspendTime=None SecsPreSuspend=0 LastSchedEval=2026-12-12T13:47:24 Scheduler=Backfill Partition=crater AllocNode:Sid=localhost:14654 ReqNodeList=(null) ExcNodeList=(null) NodeList=node1 BatchHost=node1 NumNodes=1 NumCPUs=1 NumTasks=1 CPUs/Task=1 ReqB:S:C:T=0:0:*:* TRES=cpu=1,node=1,billing=1 Socks/Node=* NtasksPerN:B:S:C=0:0:*:* CoreSpec=* MinCPUsNode=1 MinMemoryNode=0 MinTmpDiskNode=0 Features=(null) DelayBoot=00:00:00 OverSubscribe=OK Contiguous=0 Licenses=(null) Network=(null) Command=/shared/crater/jobs/t/s.sh sleep 300 WorkDir=/shared/crater/jobs/t StdErr=/shared/crater/jobs/t/out5 StdIn=/dev/null StdOut=/shared/crater/jobs/t/out5 Power= 
)";
constexpr const char* kCancelled =
    R"(JobId=2 JobName=crater-t2 UserId=root(0) GroupId=root(0) MCS_label=N/A Priority=4294901758 Nice=0 Account=(null) QOS=(null) JobState=CANCELLED Reason=None Dependency=(null) Requeue=1 Restarts=0 BatchFlag=1 Reboot=0 ExitCode=0:15 RunTime=00:00:01 TimeLimit=00:01:00 TimeMin=N/A SubmitTime=2026-12-12T13:42:40 EligibleTime=2026-12-12T13:42:40 AccrueTime=2026-12-12T13:42:40 StartTime=2026-12-12T13:42:41 EndTime=2026-12-12T13:42:42 Deadline=N/A SuspendTime=None SecsPreSuspend=0 LastSchedEval=2026-12-12T13:42:41 Scheduler=Main Partition=crater AllocNode:Sid=localhost:14654 ReqNodeList=(null) ExcNodeList=(null) NodeList=node1 BatchHost=node1 NumNodes=1 NumCPUs=2 NumTasks=2 CPUs/Task=1 ReqB:S:C:T=0:0:*:* TRES=cpu=2,node=1,billing=2 Socks/Node=* NtasksPerN:B:S:C=0:0:*:* CoreSpec=* MinCPUsNode=1 MinMemoryNode=0 MinTmpDiskNode=0 Features=(null) DelayBoot=00:00:00 OverSubscribe=OK Contiguous=0 Licenses=(null) Network=(null) Command=/shared/crater/jobs/t/s.sh sleep 100 WorkDir=/shared/crater/jobs/t StdErr=/shared/crater/jobs/t/out2 StdIn=/dev/null StdOut=/shared/crater/jobs/t/out2 Power= 
)";

std::string Field(const std::map<std::string, std::string>& fields, const std::string& key) {
  const auto it = fields.find(key);
  return it == fields.end() ? "<none>" : it->second;
}

TEST(SlurmParse, SbatchParsablePrintsTheId) {
  EXPECT_EQ(ParseSbatchJobId("1\n").value_or(""), "1");
  EXPECT_EQ(ParseSbatchJobId("4242;cluster-a\n").value_or(""), "4242");
  EXPECT_FALSE(ParseSbatchJobId("sbatch: error: Batch job submission failed\n"));
  EXPECT_FALSE(ParseSbatchJobId(""));
}

TEST(SlurmParse, SqueueLines) {
  const auto jobs = ParseSqueue(kSqueue);
  ASSERT_EQ(jobs.size(), 3u);
  EXPECT_EQ(jobs.at("3").state, "COMPLETED") << "the later listing wins";
  EXPECT_EQ(jobs.at("2").state, "CANCELLED");
  EXPECT_EQ(jobs.at("1").state, "FAILED");
  EXPECT_EQ(jobs.at("1").reason, "NonZeroExitCode");
  EXPECT_EQ(jobs.at("1").name, "crater-t1");
  EXPECT_EQ(jobs.at("1").restarts, 1);
  EXPECT_EQ(jobs.at("3").restarts, 0);
  const auto waiting = ParseSqueue("3|PENDING|BeginTime|2|crater-t3|\n");
  EXPECT_EQ(waiting.at("3").reason, "BeginTime");
  EXPECT_EQ(waiting.at("3").restarts, 2);
  // A name is the last field, so it may hold the separator; a stray line is skipped.
  const auto odd = ParseSqueue("squeue: warning: something\n7|RUNNING|None|0|a|b|\n");
  ASSERT_EQ(odd.size(), 1u);
  EXPECT_EQ(odd.at("7").name, "a|b");
}

TEST(SlurmParse, ScontrolShowJobOneLiner) {
  const auto failed = ParseScontrolJob(kFailed);
  EXPECT_EQ(Field(failed, "JobId"), "1");
  EXPECT_EQ(Field(failed, "JobName"), "crater-t1");
  EXPECT_EQ(Field(failed, "JobState"), "FAILED");
  EXPECT_EQ(Field(failed, "ExitCode"), "3:0");
  EXPECT_EQ(Field(failed, "TimeLimit"), "00:01:00");
  EXPECT_EQ(Field(failed, "Command"),
            "/shared/crater/jobs/t/s.sh -- sh -c echo hi $SLURM_PROCID; exit 3");
  EXPECT_EQ(Field(failed, "WorkDir"), "/shared/crater/jobs/t");
  EXPECT_EQ(Field(failed, "TRES"), "cpu=2,node=1,billing=2");
  EXPECT_EQ(Field(failed, "AllocNode:Sid"), "localhost:14654");
  EXPECT_EQ(Field(failed, "Power"), "");
  EXPECT_EQ(Field(ParseScontrolJob(kPending), "Reason"), "Resources");
  const auto timeout = ParseScontrolJob(kTimeout);
  EXPECT_EQ(Field(timeout, "JobState"), "TIMEOUT");
  EXPECT_EQ(Field(timeout, "Reason"), "TimeLimit");
  EXPECT_EQ(Field(timeout, "ExitCode"), "0:15");
}

TEST(SlurmStates, PhaseOfEachState) {
  EXPECT_EQ(PhaseOf("PENDING"), SlurmPhase::kWaiting);
  EXPECT_EQ(PhaseOf("REQUEUED"), SlurmPhase::kWaiting);
  for (const char* s : {"RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED"}) {
    EXPECT_EQ(PhaseOf(s), SlurmPhase::kRunning) << s;
  }
  for (const char* s : {"COMPLETED", "FAILED", "CANCELLED", "CANCELLED by 0", "TIMEOUT",
                        "NODE_FAIL", "OUT_OF_MEMORY", "PREEMPTED", "BOOT_FAIL", "DEADLINE"}) {
    EXPECT_EQ(PhaseOf(s), SlurmPhase::kEnded) << s;
  }
}

TEST(SlurmStates, EndsMapToOurs) {
  const ExitStatus completed = EndOf("COMPLETED", "0:0", "00:10:00");
  EXPECT_TRUE(completed.known);
  EXPECT_EQ(completed.exit_code, 0);
  EXPECT_EQ(completed.ended_by_batch_system, crater::v1::JOB_STATE_UNSPECIFIED)
      << "the exit code decides";
  const ExitStatus failed = EndOf("FAILED", "3:0", "00:01:00");
  EXPECT_EQ(failed.exit_code, 3);
  EXPECT_EQ(failed.ended_by_batch_system, crater::v1::JOB_STATE_UNSPECIFIED);
  const auto t = ParseScontrolJob(kTimeout);
  const ExitStatus timeout = EndOf(t.at("JobState"), t.at("ExitCode"), t.at("TimeLimit"));
  EXPECT_EQ(timeout.ended_by_batch_system, crater::v1::FAILED);
  EXPECT_EQ(timeout.batch_reason, "time limit of 00:01:00 reached (Slurm TIMEOUT)");
  EXPECT_EQ(timeout.signal, 15);
  const auto c = ParseScontrolJob(kCancelled);
  EXPECT_EQ(EndOf(c.at("JobState"), c.at("ExitCode"), "").ended_by_batch_system,
            crater::v1::CANCELLED);
  EXPECT_NE(EndOf("NODE_FAIL", "0:0", "").batch_reason.find("node"), std::string::npos);
  EXPECT_NE(EndOf("OUT_OF_MEMORY", "0:125", "").batch_reason.find("out of memory"),
            std::string::npos);
  EXPECT_EQ(EndOf("OUT_OF_MEMORY", "0:125", "").ended_by_batch_system, crater::v1::FAILED);
  EXPECT_FALSE(EndOf("FAILED", "", "").known) << "no ExitCode: unknown";
}

TEST(RunCommand, ArgumentsGoStraightToTheProgram) {
  // No shell: the argument reaches printf as it is, ';' and '$' included.
  const CommandResult r =
      RunCommand({"printf", "%s|", "a b; echo $HOME"}, std::chrono::seconds(10));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, "a b; echo $HOME|");
  const CommandResult env = RunCommand({"sh", "-c", "echo \"$CRATER_X\" >&2; exit 7"},
                                       std::chrono::seconds(10), {{"CRATER_X", "given"}});
  EXPECT_EQ(env.exit_code, 7);
  EXPECT_EQ(env.err, "given\n");
  const CommandResult missing = RunCommand({"crater-no-such-program"}, std::chrono::seconds(10));
  EXPECT_EQ(missing.exit_code, -1);
  EXPECT_NE(missing.error.find("cannot run"), std::string::npos) << missing.error;
}

TEST(RunCommand, AHangingCommandIsKilledAtItsTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const CommandResult r = RunCommand({"sleep", "30"}, std::chrono::milliseconds(300));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  EXPECT_EQ(r.exit_code, -1);
  EXPECT_NE(r.error.find("did not finish"), std::string::npos) << r.error;
}

std::string Tiny() {
  std::ifstream file(fs::path(CRATER_SOURCE_DIR) / "deploy/scenes/tiny.json");
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

TEST(TimeLimit, EstimateFromTheSpec) {
  // tiny.json: 4770 grains inserted, dt = 0.1 T_R of a 0.75 mm grain (about 6.6 µs).
  const auto impact = MaxParticleSteps(Tiny(), /*prepares_bed=*/false, /*bed_only=*/false);
  const auto whole = MaxParticleSteps(Tiny(), /*prepares_bed=*/true, /*bed_only=*/false);
  const auto bed = MaxParticleSteps(Tiny(), /*prepares_bed=*/true, /*bed_only=*/true);
  ASSERT_TRUE(impact && whole && bed);
  EXPECT_NEAR(*whole / *impact, (0.15 + 1.0 + 0.02) / 0.15, 1e-9);
  EXPECT_NEAR(*bed / *impact, (1.0 + 0.02) / 0.15, 1e-9);
  EXPECT_GT(*impact, 4770 * 0.15 / 1e-5);
  EXPECT_LT(*impact, 4770 * 0.15 / 1e-6);
  EXPECT_FALSE(MaxParticleSteps("{not json", true, false));

  TimeLimitPolicy policy{30, 600, 0};
  EXPECT_EQ(TimeLimitMinutes(policy, whole), 30) << "no throughput: the default";
  policy.particle_steps_per_second = *whole / 120.0;  // the bound takes 2 minutes
  EXPECT_EQ(TimeLimitMinutes(policy, whole), 32);
  EXPECT_EQ(TimeLimitMinutes(policy, std::nullopt), 30);
  policy.particle_steps_per_second = *whole / 1e6;
  EXPECT_EQ(TimeLimitMinutes(policy, whole), 600) << "clamped to the maximum";
}

TEST(SlurmLauncher, SbatchArgumentsAreOneVector) {
  SlurmLauncherOptions o;
  o.solver_path = "/opt/crater/bin/crater-solve";
  o.ranks = 2;
  o.partition = "short";
  o.account = "granular";
  o.sbatch_options = {"--qos=normal"};
  SlurmLauncher launcher(o);
  LaunchRequest r{"00000000000000ab",
                  "/data/jobs/00000000000000ab",
                  "/data/jobs/00000000000000ab/spec.json",
                  "/data/jobs/00000000000000ab/events.log",
                  "/data/beds",
                  "/data/jobs/00000000000000ab/solver.log",
                  "/data/jobs/00000000000000ab/solver.err",
                  false,
                  "",
                  0};
  const std::vector<std::string> args = launcher.SbatchArguments(r, 45);
  const std::vector<std::string> expected{"sbatch",
                                          "--parsable",
                                          "--job-name=crater-00000000000000ab",
                                          "--chdir=/data/jobs/00000000000000ab",
                                          "--ntasks=2",
                                          "--time=45",
                                          "--requeue",
                                          "--signal=B:USR1@300",
                                          "--open-mode=append",
                                          "--output=/data/jobs/00000000000000ab/solver.log",
                                          "--error=/data/jobs/00000000000000ab/solver.err",
                                          "--partition=short",
                                          "--account=granular",
                                          "--qos=normal",
                                          "/data/jobs/00000000000000ab/slurm-job.sh",
                                          "3",
                                          "scontrol",
                                          "scancel",
                                          "--mpi=pmix",
                                          "/opt/crater/bin/crater-solve",
                                          "--spec",
                                          "/data/jobs/00000000000000ab/spec.json",
                                          "--out",
                                          "/data/jobs/00000000000000ab",
                                          "--events",
                                          "/data/jobs/00000000000000ab/events.log",
                                          "--bed-cache",
                                          "/data/beds"};
  EXPECT_EQ(args, expected);
  const auto short_job = launcher.SbatchArguments(r, 1);
  EXPECT_NE(std::find(short_job.begin(), short_job.end(), "--signal=B:USR1@30"), short_job.end())
      << "warned at most half its limit before it";
  EXPECT_EQ(launcher.Adopt(r, "12345"), nullptr) << "a local handle is not Slurm's";
  EXPECT_EQ(launcher.Adopt(r, "slurm:"), nullptr);
  EXPECT_EQ(launcher.Adopt(r, "slurm:12345")->handle(), "slurm:12345");
}

// The batch system's verdict settles a job the solver did not end itself; the solver's own
// terminal event and a cancel asked for through craterd come first.
TEST(JobOutcome, BatchSystemVerdicts) {
  const fs::path dir = fs::temp_directory_path() / ("crater-outcome-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EndedRun run{EndOf("TIMEOUT", "0:15", "00:01:00"),
               "",
               dir / "events.log",
               dir / "summary.json",
               "",
               dir / "solver.err"};
  Outcome out = DecideOutcome(run);
  EXPECT_EQ(out.state, crater::v1::FAILED);
  EXPECT_EQ(out.reason, "time limit of 00:01:00 reached (Slurm TIMEOUT)");
  run.cancelled_by = "alice";
  EXPECT_EQ(DecideOutcome(run).state, crater::v1::CANCELLED);
  run.cancelled_by = "";
  run.status = EndOf("CANCELLED", "0:15", "");
  EXPECT_EQ(DecideOutcome(run).state, crater::v1::CANCELLED);
  crater::append_event(run.events, crater::state_event(crater::v1::SUCCEEDED, ""));
  EXPECT_EQ(DecideOutcome(run).state, crater::v1::SUCCEEDED)
      << "the solver finished before the limit";
  fs::remove_all(dir);
}

}  // namespace
