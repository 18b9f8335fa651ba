// georover campaign SPEC.toml — runs a command over swept scenario parameters and seeds on every local core
// (apps/georover/campaign.h for the spec): one child `georover COMMAND variant.toml --seed N --json --no-log`
// per run, its metrics and verdict into one SQLite table (committed per run) and a CSV; a campaign killed and
// restarted skips the runs its table already has and ends with the same table.
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "apps/georover/campaign.h"
#include "apps/georover/campaign_mpi.h"
#include "apps/georover/campaign_summary.h"
#include "apps/georover/commands.h"
#include "apps/georover/options.h"
#include "apps/georover/progress.h"
#include "apps/georover/stop_signals.h"
#include "sim/scenario/scenario.h"
#include "telemetry/csv_writer.h"

extern char** environ;

namespace georover_cli {
namespace {

struct CampaignArgs {
  std::string spec;
  std::string out;
  int jobs = 0;
  bool json = false;
  bool mpi = false;
};

// The campaign's table: created if missing, one committed row per finished run.
class CampaignDb {
 public:
  CampaignDb(const std::string& path, const CampaignSpec& s) : spec_(s) {
    if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) throw std::runtime_error(path + ": " + sqlite3_errmsg(db_));
    exec("PRAGMA journal_mode = WAL");
    std::string cols = "run INTEGER PRIMARY KEY, seed INTEGER";
    for (const CampaignParameter& p : s.parameters) cols += ", " + p.column + " REAL";
    for (const CampaignMetric& m : s.metrics) cols += ", " + m.name;
    cols += ", pass INTEGER, status TEXT, exit_code INTEGER, wall_s REAL";
    exec("CREATE TABLE IF NOT EXISTS " + s.name + " (" + cols + ")");
    // A table made by another spec under the same name is not resumed.
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db_, ("SELECT * FROM " + s.name + " LIMIT 0").c_str(), -1, &st, nullptr);
    std::string have;
    for (int i = 0; st && i < sqlite3_column_count(st); ++i) have += std::string(i ? "," : "") + sqlite3_column_name(st, i);
    sqlite3_finalize(st);
    std::string want = "run,seed";
    for (const CampaignParameter& p : s.parameters) want += "," + p.column;
    for (const CampaignMetric& m : s.metrics) want += "," + m.name;
    want += ",pass,status,exit_code,wall_s";
    if (have != want)
      throw std::runtime_error(path + ": its table " + s.name + " has other columns (" + have + "): another spec wrote it; use another --out");
  }
  ~CampaignDb() { sqlite3_close(db_); }
  // run → (seed, values) already done.
  std::map<int, std::pair<uint64_t, std::vector<double>>> done() const {
    std::map<int, std::pair<uint64_t, std::vector<double>>> out;
    std::string q = "SELECT run, seed";
    for (const CampaignParameter& p : spec_.parameters) q += ", " + p.column;
    q += " FROM " + spec_.name;
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db_, q.c_str(), -1, &st, nullptr);
    while (st && sqlite3_step(st) == SQLITE_ROW) {
      std::vector<double> v;
      for (size_t i = 0; i < spec_.parameters.size(); ++i) v.push_back(sqlite3_column_double(st, int(i) + 2));
      out[sqlite3_column_int(st, 0)] = {uint64_t(sqlite3_column_int64(st, 1)), v};
    }
    sqlite3_finalize(st);
    return out;
  }
  void insert(const PlannedRun& r, const std::vector<nlohmann::json>& metrics, bool pass, const std::string& status, int exit_code,
              double wall_s) {
    std::string q = "INSERT INTO " + spec_.name + " VALUES (?, ?";
    for (size_t i = 0; i < spec_.parameters.size() + spec_.metrics.size() + 4; ++i) q += ", ?";
    q += ")";
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, q.c_str(), -1, &st, nullptr) != SQLITE_OK) throw std::runtime_error(sqlite3_errmsg(db_));
    int k = 1;
    sqlite3_bind_int(st, k++, r.index);
    sqlite3_bind_int64(st, k++, int64_t(r.seed));
    for (double v : r.values) sqlite3_bind_double(st, k++, v);
    for (const nlohmann::json& m : metrics) {
      if (m.is_number()) sqlite3_bind_double(st, k++, m.get<double>());
      else if (m.is_boolean()) sqlite3_bind_int(st, k++, m.get<bool>() ? 1 : 0);
      else if (m.is_string()) sqlite3_bind_text(st, k++, m.get<std::string>().c_str(), -1, SQLITE_TRANSIENT);
      else if (m.is_null()) sqlite3_bind_null(st, k++);
      else sqlite3_bind_text(st, k++, m.dump().c_str(), -1, SQLITE_TRANSIENT);
    }
    sqlite3_bind_int(st, k++, pass ? 1 : 0);
    sqlite3_bind_text(st, k++, status.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(st, k++, exit_code);
    sqlite3_bind_double(st, k++, wall_s);
    const int rc = sqlite3_step(st);
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE) throw std::runtime_error(std::string("campaign table: ") + sqlite3_errmsg(db_));
  }
  // Every row in run order, as text cells for the CSV.
  std::pair<std::vector<std::string>, std::vector<std::vector<std::string>>> rows() const {
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(db_, ("SELECT * FROM " + spec_.name + " ORDER BY run").c_str(), -1, &st, nullptr);
    std::vector<std::string> cols;
    for (int i = 0; i < sqlite3_column_count(st); ++i) cols.emplace_back(sqlite3_column_name(st, i));
    std::vector<std::vector<std::string>> out;
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int i = 0; i < sqlite3_column_count(st); ++i) {
        const int t = sqlite3_column_type(st, i);
        if (t == SQLITE_NULL) row.emplace_back("");
        else if (t == SQLITE_TEXT) row.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(st, i)));
        else {
          char b[40];
          std::snprintf(b, sizeof b, "%.10g", sqlite3_column_double(st, i));
          row.emplace_back(b);
        }
      }
      out.push_back(row);
    }
    sqlite3_finalize(st);
    return {cols, out};
  }

 private:
  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string m = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error("campaign table: " + m);
    }
  }
  sqlite3* db_ = nullptr;
  const CampaignSpec& spec_;
};

// One child run: `georover COMMAND variant --seed N --json --no-log OPTIONS`, stdout read through a pipe.
struct Child {
  pid_t pid = -1;
  int fd = -1;
  std::string out;
  PlannedRun run;
  std::chrono::steady_clock::time_point start;
};

Child spawn_run(const std::string& exe, const CampaignSpec& s, const PlannedRun& r, const std::string& variant, const std::string& err_path) {
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) throw std::runtime_error("pipe: failed");
  std::vector<std::string> args = {exe, s.command, variant, "--seed", std::to_string(r.seed), "--json", "--no-log"};
  args.insert(args.end(), s.options.begin(), s.options.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, p[1], STDOUT_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  Child c;
  c.run = r;
  c.start = std::chrono::steady_clock::now();
  const int rc = posix_spawn(&c.pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(p[1]);
  if (rc != 0) {
    ::close(p[0]);
    throw std::runtime_error("cannot start " + exe + ": " + std::strerror(rc));
  }
  c.fd = p[0];
  return c;
}


// A finished run as it travels from its rank to rank 0.
struct RunRecord {
  int run = 0;
  int rank = 0;  ///< the rank that ran it
  std::vector<nlohmann::json> metrics;
  bool pass = false;
  std::string status;
  int exit_code = 0;
  double wall_s = 0;
};

std::string to_text(const RunRecord& r) {
  return nlohmann::json{{"run", r.run}, {"rank", r.rank}, {"metrics", r.metrics}, {"pass", r.pass}, {"status", r.status}, {"exit_code", r.exit_code},
                        {"wall_s", r.wall_s}}
      .dump();
}

RunRecord from_text(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  RunRecord r;
  r.run = j.at("run").get<int>();
  r.rank = j.at("rank").get<int>();
  r.metrics = j.at("metrics").get<std::vector<nlohmann::json>>();
  r.pass = j.at("pass").get<bool>();
  r.status = j.at("status").get<std::string>();
  r.exit_code = j.at("exit_code").get<int>();
  r.wall_s = j.at("wall_s").get<double>();
  return r;
}

// The record of a child that has ended (its output read to the end).
RunRecord finish_child(Child& c, const CampaignSpec& s) {
  ::close(c.fd);
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  RunRecord rec;
  rec.run = c.run.index;
  rec.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - c.start).count();
  rec.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  rec.status = "ok";
  try {
    const nlohmann::json j = nlohmann::json::parse(c.out);
    for (const CampaignMetric& m : s.metrics) rec.metrics.push_back(json_at(j, m.json));
    rec.pass = rec.exit_code == 0 && campaign_passes(s, rec.metrics);
  } catch (const nlohmann::json::exception&) {
    rec.metrics.assign(s.metrics.size(), nullptr);
    rec.status = "failed";
  }
  if (rec.exit_code != 0 && rec.status == "ok") rec.status = "exit " + std::to_string(rec.exit_code);
  // A run cut by Ctrl-C is not recorded: the restart runs it again.
  if (WIFSIGNALED(status) && StopSignals::signal() != 0) rec.status.clear();
  return rec;
}

std::string base_scenario_text(const CampaignSpec& s) {
  const std::string embedded = sim::embedded_scenario_text(s.scenario);
  if (!embedded.empty() && !std::filesystem::exists(s.scenario)) return embedded;
  std::ifstream f(s.scenario);
  std::stringstream t;
  t << f.rdbuf();
  return t.str();
}

std::string variant_path(const std::string& dir, int index, const char* ext) {
  return (std::filesystem::path(dir) / "runs" / ("run_" + std::to_string(index) + ext)).string();
}

// The whole campaign; with `mpi`, this rank's share of it (rank 0 also gathers and writes everything).
int run_campaign(const CampaignArgs& a, CampaignMpi* mpi) {
  const char* who = "georover campaign";
  const bool root = !mpi || mpi->rank() == 0;
  const int ranks = mpi ? mpi->size() : 1;
  namespace fs = std::filesystem;
  CampaignSpec s;
  try {
    s = load_campaign(a.spec);  // every rank reads the spec (the same file on every host), all fail alike
  } catch (const CampaignError& e) {
    if (root) std::cerr << who << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::string base = base_scenario_text(s);
  const std::vector<PlannedRun> plan = plan_campaign(s);
  const std::string dir = a.out.empty() ? "campaign-out/" + s.name : a.out;
  std::unique_ptr<CampaignDb> db;
  std::vector<int> done_runs;
  int setup = kExitOk;
  if (root) {
    try {
      fs::create_directories(fs::path(dir) / "runs");
      // Every variant is checked before anything runs: a value its scenario refuses is the spec's error.
      for (const PlannedRun& r : plan) {
        const std::string text = campaign_variant(base, s, r);
        try {
          (void)sim::load_scenario_text(text, s.scenario, fs::path(s.scenario).parent_path().string());
        } catch (const sim::ScenarioError& e) {
          throw CampaignError(a.spec + ": run " + std::to_string(r.index) + " (seed " + std::to_string(r.seed) +
                              "): its scenario is refused: " + e.what());
        }
        std::ofstream(variant_path(dir, r.index, ".toml")) << text;
        if (r.index > 2000) break;  // a long plan: the first 2000 checked, the rest written as they run
      }
      db = std::make_unique<CampaignDb>((fs::path(dir) / "campaign.sqlite").string(), s);
      for (const auto& [i, sv] : db->done()) {
        if (i >= int(plan.size()) || plan[size_t(i)].seed != sv.first || plan[size_t(i)].values != sv.second)
          throw std::runtime_error(dir + "/campaign.sqlite: run " + std::to_string(i) +
                                   " was made by another version of this spec: use another --out, or delete it");
        done_runs.push_back(i);
      }
    } catch (const CampaignError& e) {
      std::cerr << who << ": " << e.what() << "\n";
      setup = kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << who << ": " << e.what() << "\n";
      setup = kExitFailure;
    }
  }
  if (mpi) {
    mpi->broadcast(&setup);
    if (setup == kExitOk) mpi->broadcast(&done_runs);
  }
  if (setup != kExitOk) return setup;
  if (!root) {
    std::error_code ec;
    fs::create_directories(fs::path(dir) / "runs", ec);  // on another host: its own copy of the variants
    if (ec) {
      std::cerr << who << " (rank " << mpi->rank() << "): " << dir << "/runs: " << ec.message() << "\n";
      mpi->abort(kExitFailure);
    }
  }
  // Under MPI a rank is one slot: one run at a time unless --jobs says otherwise.
  const int jobs = a.jobs > 0 ? a.jobs : mpi ? 1 : int(std::max(1u, std::thread::hardware_concurrency()));
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const std::set<int> done(done_runs.begin(), done_runs.end());
  std::vector<PlannedRun> todo, mine;
  for (const PlannedRun& r : plan)
    if (!done.count(r.index)) todo.push_back(r);
  for (size_t k = 0; k < todo.size(); ++k)
    if (int(k % size_t(ranks)) == (mpi ? mpi->rank() : 0)) mine.push_back(todo[k]);
  const bool tty = root && isatty(STDERR_FILENO) && !a.json;
  ProgressBar bar(tty ? stderr : nullptr, "runs");
  const StopSignals stop_signals;
  std::vector<Child> running;
  size_t next = 0, finished = 0, failed = 0;
  std::vector<int> by_rank(size_t(ranks), 0);
  std::string io_error;
  const auto record = [&](const RunRecord& rec) {
    if (rec.status.empty()) return;  // interrupted
    if (rec.rank >= 0 && rec.rank < ranks) ++by_rank[size_t(rec.rank)];
    db->insert(plan[size_t(rec.run)], rec.metrics, rec.pass, rec.status, rec.exit_code, rec.wall_s);
    ++finished;
    failed += rec.status != "ok";
  };
  const auto t0 = std::chrono::steady_clock::now();
  while ((next < mine.size() || !running.empty() || (root && mpi && mpi->done_ranks() < ranks - 1)) && io_error.empty()) {
    while (StopSignals::signal() == 0 && next < mine.size() && int(running.size()) < jobs) {
      const PlannedRun& r = mine[next++];
      const std::string vp = variant_path(dir, r.index, ".toml");
      if (!fs::exists(vp)) std::ofstream(vp) << campaign_variant(base, s, r);
      try {
        running.push_back(spawn_run(exe, s, r, vp, variant_path(dir, r.index, ".err")));
      } catch (const std::exception& e) {
        io_error = e.what();
        break;
      }
    }
    if (StopSignals::signal() != 0) next = mine.size();  // start nothing more
    std::vector<pollfd> pf;
    for (const Child& c : running) pf.push_back({c.fd, POLLIN, 0});
    if (pf.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));  // rank 0 waiting for the others
    else ::poll(pf.data(), pf.size(), mpi ? 20 : 200);
    for (size_t i = 0; i < running.size();) {
      Child& c = running[i];
      char buf[65536];
      ssize_t n = 0;
      if (pf[i].revents & (POLLIN | POLLHUP)) n = ::read(c.fd, buf, sizeof buf);
      if (n > 0) {
        c.out.append(buf, size_t(n));
        ++i;
        continue;
      }
      if (n < 0 || !(pf[i].revents & (POLLIN | POLLHUP))) {
        ++i;
        continue;
      }
      RunRecord rec = finish_child(c, s);  // end of its output: the run is over
      rec.rank = mpi ? mpi->rank() : 0;
      try {
        if (root) record(rec);
        else if (!rec.status.empty()) mpi->send_record(to_text(rec));
      } catch (const std::exception& e) {
        io_error = e.what();
      }
      running.erase(running.begin() + long(i));
      pf.erase(pf.begin() + long(i));
    }
    if (root && mpi) {
      try {
        while (const std::optional<std::string> t = mpi->poll_record()) record(from_text(*t));
      } catch (const std::exception& e) {
        io_error = e.what();
      }
    }
    if (tty) bar.update(double(finished), double(todo.size()));
  }
  if (tty) bar.finish(double(finished));
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!io_error.empty()) {
    for (Child& c : running) ::kill(c.pid, SIGTERM);
    std::cerr << who << (root ? "" : " (rank " + std::to_string(mpi->rank()) + ")") << ": " << io_error << "\n";
    if (mpi) mpi->abort(kExitFailure);
    return kExitFailure;
  }
  const int sig = StopSignals::signal();
  if (!root) {
    mpi->send_done();
    return sig ? 128 + sig : kExitOk;
  }
  // The CSV, the HTML summary and the printed summary, from the table (resumed runs included).
  const auto [cols, rows] = db->rows();
  const CampaignSummary sum = summarise_campaign(s, cols, rows);
  try {
    telemetry::CsvWriter csv((fs::path(dir) / "runs.csv").string(), cols);
    for (const auto& r : rows) csv.row_text(r);
    csv.close();
    const std::string html_path = (fs::path(dir) / "summary.html").string();
    std::ofstream html(html_path);
    html << campaign_summary_html(s, sum);
    if (!html.flush()) throw std::runtime_error(html_path + ": cannot write");
  } catch (const std::exception& e) {
    std::cerr << who << ": " << e.what() << "\n";
    return kExitFailure;
  }
  nlohmann::json j;
  j["campaign"] = s.name;
  j["runs"] = plan.size();
  j["done"] = rows.size();
  j["resumed_from"] = done.size();
  j["ran_now"] = finished;
  j["failed"] = failed;
  j["passed"] = sum.passed;
  j["success_rate"] = rows.empty() ? nlohmann::json(nullptr) : nlohmann::json(sum.rate);
  j["success_rate_95ci"] = {sum.rate_lo, sum.rate_hi};
  j["jobs"] = jobs;
  j["ranks"] = ranks;
  j["ran_by_rank"] = by_rank;
  j["wall_s"] = wall_s;
  j["runs_per_hour"] = finished > 0 ? 3600.0 * double(finished) / wall_s : 0.0;
  j["files"] = {dir + "/campaign.sqlite", dir + "/runs.csv", dir + "/summary.html"};
  j["interrupted"] = sig != 0;
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("campaign %s: %zu of %zu runs done (%zu resumed, %zu now on %d rank%s x %d jobs in %.1f s, %zu failed to run)\n",
                s.name.c_str(), rows.size(), plan.size(), done.size(), finished, ranks, ranks == 1 ? "" : "s", jobs, wall_s, failed);
    std::printf("  passed %d of %zu: %.1f %% (95 %% CI %.1f–%.1f %%)\n", sum.passed, rows.size(), 100 * sum.rate, 100 * sum.rate_lo,
                100 * sum.rate_hi);
    std::printf("  table %s/campaign.sqlite (%s), %s/runs.csv, %s/summary.html\n", dir.c_str(), s.name.c_str(), dir.c_str(), dir.c_str());
  }
  return sig ? 128 + sig : kExitOk;
}

}  // namespace

void register_campaign(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<CampaignArgs>();
  auto* cmd = app.add_subcommand("campaign",
                                 "Run sim, navigate or mission over swept scenario parameters and seeds on every core (or on "
                                 "every rank of `mpirun … --mpi`): one SQLite table, a CSV of runs x parameters x metrics "
                                 "and an HTML summary with plots and confidence intervals; killed and restarted, it resumes");
  cmd->add_option("spec", a->spec, "The campaign's TOML spec")->required();
  cmd->add_option("--out", a->out, "Output folder (default campaign-out/<name>)");
  add_integer(*cmd, "--jobs", &a->jobs, NumericSpec{1, 256, false, false, true, ""},
              "Runs at a time (default: every core of this machine; 1 per rank with --mpi)");
  cmd->add_flag("--json", a->json, "Print the summary as JSON");
  cmd->add_flag("--mpi", a->mpi,
                "Under mpirun (OpenMPI): the runs are sharded by rank, rank 0 gathers them into the table and writes "
                "the outputs (the spec and scenario must be at the same path on every host)");
  cmd->callback([a, exit_code] {
    if (!a->mpi) {
      *exit_code = run_campaign(*a, nullptr);
      return;
    }
    std::unique_ptr<CampaignMpi> mpi;
    try {
      mpi = std::make_unique<CampaignMpi>();
    } catch (const std::exception& e) {
      std::cerr << "georover campaign: --mpi: " << e.what() << "\n";
      *exit_code = kExitFailure;
      return;
    }
    *exit_code = run_campaign(*a, mpi.get());
  });
}

}  // namespace georover_cli
