// Benchmark of `georover campaign` as a user runs it (the built binary, child processes): runs per hour with 1
// and with 2 workers on the same spec, the speed-up between them, and missions per hour (the default mission,
// start to DONE, on every core), also expressed as thirty-minute missions per hour (issue 13's yardstick).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <nlohmann/json.hpp>

#include "telemetry/sqlite_reader.h"

namespace {

namespace fs = std::filesystem;

// Runs a campaign spec from scratch and returns its --json summary.
nlohmann::json run_campaign(const std::string& spec_text, const std::string& tag, int jobs) {
  const fs::path d = fs::temp_directory_path() / ("georover_bench_campaign_" + std::to_string(getpid()) + "_" + tag);
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "spec.toml") << spec_text;
  const std::string cmd = std::string(GEOROVER_CLI) + " campaign " + (d / "spec.toml").string() + " --json --jobs " +
                          std::to_string(jobs) + " --out " + (d / "out").string() + " 2>/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + cmd);
  std::string out;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  if (::pclose(p) != 0) throw std::runtime_error(cmd + " failed");
  nlohmann::json j = nlohmann::json::parse(out);
  j["dir"] = (d / "out").string();
  return j;
}

// Twelve 300 s drives of the mine gallery (about 1 s of wall clock each): long enough that starting a process
// is a small part of a run.
const char* kSimSpec = R"([campaign]
name = "bench_sim"
command = "sim"
scenario = "mine_gallery"
options = ["--duration", "300"]
seeds = [1, 12]

[[campaign.metric]]
json = "distance_m"
)";

void BM_CampaignRunsPerHour(benchmark::State& state) {
  double one = 0, two = 0;
  for (auto _ : state) {
    one = run_campaign(kSimSpec, "one", 1)["runs_per_hour"].get<double>();
    two = run_campaign(kSimSpec, "two", 2)["runs_per_hour"].get<double>();
  }
  state.counters["runs_per_hour_1_worker"] = one;
  state.counters["runs_per_hour_2_workers"] = two;
  state.counters["speedup"] = two / one;
}
BENCHMARK(BM_CampaignRunsPerHour)->Unit(benchmark::kSecond)->Iterations(1);

// The default mission on six seeds, on both cores.
const char* kMissionSpec = R"([campaign]
name = "bench_mission"
command = "mission"
scenario = "mine_mission"
seeds = [1, 6]

[[campaign.metric]]
json = "sim_time_s"

[[campaign.metric]]
name = "mission_status"
json = "status"
)";

void BM_CampaignMissionsPerHour(benchmark::State& state) {
  double per_hour = 0, sim_s = 0;
  for (auto _ : state) {
    const nlohmann::json j = run_campaign(kMissionSpec, "mission", 2);
    per_hour = j["runs_per_hour"].get<double>();
    const telemetry::SqliteRows rows =
        telemetry::SqliteReader(j["dir"].get<std::string>() + "/campaign.sqlite").query("SELECT avg(sim_time_s) FROM bench_mission");
    sim_s = rows.rows.at(0).at(0).real();
  }
  state.counters["missions_per_hour"] = per_hour;
  state.counters["mission_sim_s"] = sim_s;
  // The same simulated seconds per hour, in thirty-minute missions.
  state.counters["thirty_min_missions_per_hour"] = per_hour * sim_s / 1800.0;
}
BENCHMARK(BM_CampaignMissionsPerHour)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
