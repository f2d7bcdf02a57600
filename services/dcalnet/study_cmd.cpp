// dcalnet study SWEEP.yaml --out DIR [-j N] [--shard I/N] [--no-validate] [--no-figures]
// dcalnet study merge DIR... [--out DIR] [-j N] [--shard I/N]
//
// Runs a robustness sweep (common/study) in process, every point cached in DIR/points/ under the
// SHA-256 of what determines it, then finds the margins (bisection), classifies every divergence,
// re-runs the `validate:` points through `dcalnet launch` (lockstep: must equal the in-process
// run bit for bit; realtime on both vendors), and writes DIR/study.json, DIR/figures/*.png and
// DIR/report.md (study_report.cpp). `--shard I/N` computes every N-th grid point only (I in
// 0..N−1) and stops; `merge` joins shard folders and finishes the study (its refinement pass can
// be sharded too: every N-th margin).
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/exit_codes.hpp"
#include "study/study.hpp"
#include "study_report.hpp"
#include "subcommand.hpp"

namespace dcalnet::cli {

namespace {

namespace fs = std::filesystem;

struct StudyArgs {
  std::string sweep;
  std::string out;
  int jobs = 2;
  std::string shard;
  bool no_validate = false;
  bool no_figures = false;
  std::vector<std::string> merge_dirs;
};

std::atomic<bool> g_cancel{false};
extern "C" void on_sigint(int) { g_cancel = true; }

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::pair<int, int> parse_shard(const std::string& s) {
  if (s.empty()) return {0, 1};
  const auto slash = s.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("x");
    std::size_t u1 = 0, u2 = 0;
    const int i = std::stoi(s.substr(0, slash), &u1), n = std::stoi(s.substr(slash + 1), &u2);
    if (u1 != slash || u2 != s.size() - slash - 1 || n < 1 || i < 0 || i >= n) throw std::invalid_argument("x");
    return {i, n};
  } catch (const std::exception&) {
    throw BadInput("--shard = '" + s + "': must be I/N with 0 <= I < N (e.g. 0/4)");
  }
}

std::string eta(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  return t >= 3600 ? fmt::format("{}h{:02d}m", t / 3600, (t / 60) % 60) : fmt::format("{}m{:02d}s", t / 60, t % 60);
}

/// A line a second: done / computed / cached / remaining / ETA (from the computing rate).
class ProgressLine {
 public:
  ProgressLine(study::Evaluator& ev, long total, std::string what)
      : ev_(ev), total_(total), what_(std::move(what)), t0_(std::chrono::steady_clock::now()),
        th_([this] { loop(); }) {}
  ~ProgressLine() {
    stop_ = true;
    th_.join();
    print();
  }
  void tick(long done) { done_ = done; }

 private:
  void loop() {
    while (!stop_) {
      for (int i = 0; i < 10 && !stop_; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (!stop_) print();
    }
  }
  void print() {
    auto& st = ev_.stats();
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const long done = done_, computed = st.computed, remaining = total_ - done;
    const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
    spdlog::info("{}: {}/{} points done (computed {}, cached {}, same as another seed {}), remaining {}, "
                 "{:.1f} points/s, ETA {}",
                 what_, done, total_, computed, st.cached.load(), st.shared.load(), remaining, rate,
                 rate > 0 ? eta(static_cast<double>(remaining) / rate) : "?");
  }
  study::Evaluator& ev_;
  long total_;
  std::string what_;
  std::chrono::steady_clock::time_point t0_;
  std::atomic<long> done_{0};
  std::atomic<bool> stop_{false};
  std::thread th_;
};

void write_meta(const fs::path& out, const study::Sweep& sw) {
  const nlohmann::json j = {{"format", "dcalnet-study/1"}, {"sweep_file", sw.file.string()}, {"name", sw.name}};
  std::ofstream(out / "study-meta.json") << j.dump(2) << "\n";
}

study::Sweep sweep_of(const fs::path& dir) {
  std::ifstream in(dir / "study-meta.json");
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("sweep_file"))
    throw BadInput(dir.string() + ": not a study folder (no readable study-meta.json)");
  return study::load_sweep(j["sweep_file"].get<std::string>());
}

/// Grid pass + (unless sharded) the rest of the study.
int finish(const study::Sweep& sw, const fs::path& out, int jobs, std::pair<int, int> shard, bool grid_sharded,
           bool validate, bool figures) {
  const auto t0 = std::chrono::steady_clock::now();
  study::Cache cache(out);
  study::Evaluator ev(sw, cache);
  const auto all = study::grid_points(sw);
  std::vector<study::Point> mine;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (!grid_sharded || static_cast<int>(i % static_cast<std::size_t>(shard.second)) == shard.first)
      mine.push_back(all[i]);
  spdlog::info("study {}: {} grid points{} ({} cases x {} laws, {} seeds), {} jobs, into {}", sw.name, all.size(),
               grid_sharded ? fmt::format(", shard {}/{}: {}", shard.first, shard.second, mine.size()) : "",
               sw.cases.size(), sw.laws.size(), sw.seeds, jobs, out.string());
  std::vector<std::optional<study::PointResult>> res;
  {
    ProgressLine pl(ev, static_cast<long>(mine.size()), "grid");
    study::Progress pr{[&](long d, long) { pl.tick(d); }};
    res = study::evaluate_all(ev, mine, jobs, pr, &g_cancel);
  }
  auto& st = ev.stats();
  if (st.corrupt || st.foreign)
    spdlog::warn("cache: {} corrupt and {} foreign entries found and recomputed", st.corrupt.load(), st.foreign.load());
  if (g_cancel) {
    spdlog::warn("interrupted: {} points computed are cached in {}; the same command resumes", st.computed.load(),
                 out.string());
    return kExitInterrupted;
  }
  if (grid_sharded) {
    spdlog::info("shard {}/{} done: computed {}, cached {}; join with `dcalnet study merge`", shard.first,
                 shard.second, st.computed.load(), st.cached.load());
    return kExitCompleted;
  }
  const long grid_computed = st.computed, grid_cached = st.cached, grid_shared = st.shared;

  // Margins (shardable as a second pass: every N-th margin), then the divergence classes.
  auto margins = study::margin_tasks(sw);
  {
    std::atomic<std::size_t> next{0};
    std::atomic<long> done{0};
    ProgressLine pl(ev, static_cast<long>(margins.size()), "margins");
    std::string error;
    std::mutex emu;
    auto worker = [&] {
      for (std::size_t i; (i = next.fetch_add(1)) < margins.size();) {
        if (g_cancel) return;
        if (static_cast<int>(i % static_cast<std::size_t>(shard.second)) != shard.first) continue;
        try {
          study::refine(ev, margins[i]);
        } catch (const std::exception& e) {
          std::lock_guard lk(emu);
          error = e.what();
          return;
        }
        pl.tick(++done);
      }
    };
    std::vector<std::thread> pool;
    for (int j = 0; j < std::max(1, jobs); ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (!error.empty()) throw std::runtime_error(error);
  }
  if (g_cancel) return kExitInterrupted;
  if (shard.second > 1) {
    spdlog::info("margin shard {}/{} done; run `dcalnet study merge` without --shard to finish", shard.first,
                 shard.second);
    return kExitCompleted;
  }
  StudyOutput o;
  o.sweep = &sw;
  o.out = out;
  o.points = all;
  for (std::size_t i = 0; i < all.size(); ++i) {
    o.results.push_back(*res[i]);
    const auto e = study::point_experiment(sw, all[i]);
    o.hashes.push_back(study::sha256_hex(study::determinant(sw, all[i], e)));
    o.divergence.push_back(res[i]->bounded ? "" : study::classify(ev, all[i], *res[i]));
  }
  o.margins = margins;
  o.grid_computed = grid_computed;
  o.grid_cached = grid_cached;
  o.grid_shared = grid_shared;
  o.refinement_computed = st.computed - grid_computed;
  o.jobs = jobs;
  const int validation_failed = run_validation(o, validate);
  if (figures) draw_study_figures(o, ev);
  o.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_study_json(o);
  write_study_report(o);
  spdlog::info("study {}: {} points (computed {}, cached {}, same as another seed {}), {} refinement points, "
               "{} margins; {:.1f} s; {}", sw.name, all.size(), grid_computed, grid_cached, grid_shared,
               o.refinement_computed, margins.size(), o.wall_s, (out / "report.md").string());
  if (validation_failed > 0) {
    spdlog::error("study {}: {} validation run{} failed (study.json validation.points[].runs[].failure)", sw.name,
                  validation_failed, validation_failed == 1 ? "" : "s");
    return kExitFailed;
  }
  return kExitCompleted;
}

int run_study(const StudyArgs& a) {
  if (a.jobs < 1) throw BadInput("-j = " + std::to_string(a.jobs) + ": must be >= 1");
  const auto shard = parse_shard(a.shard);
  if (a.sweep.empty()) throw BadInput("give a sweep file (dcalnet study SWEEP.yaml --out DIR) or `study merge DIR...`");
  if (a.out.empty()) throw BadInput("--out DIR is required");
  const study::Sweep sw = study::load_sweep(a.sweep);
  const fs::path out = a.out;
  fs::create_directories(out);
  write_meta(out, sw);
  return finish(sw, out, a.jobs, shard, shard.second > 1, !a.no_validate, !a.no_figures);
}

int run_merge(const StudyArgs& a) {
  if (a.merge_dirs.empty()) throw BadInput("study merge: give the shard folders");
  const auto shard = parse_shard(a.shard);
  const fs::path out = a.out.empty() ? fs::path(a.merge_dirs.front()) : fs::path(a.out);
  const study::Sweep sw = sweep_of(a.merge_dirs.front());
  fs::create_directories(out / "points");
  long copied = 0;
  for (const auto& d : a.merge_dirs) {
    const auto other = sweep_of(d);
    if (other.file != sw.file) throw BadInput(d + ": a shard of another sweep (" + other.file.string() + ")");
    if (fs::equivalent(fs::path(d), out)) continue;
    for (const auto& f : fs::directory_iterator(fs::path(d) / "points")) {
      if (f.path().extension() != ".json") continue;
      const auto dst = out / "points" / f.path().filename();
      if (!fs::exists(dst)) {
        fs::copy_file(f.path(), dst);
        ++copied;
      }
    }
  }
  write_meta(out, sw);
  spdlog::info("merge: {} entries copied into {}", copied, out.string());
  return finish(sw, out, a.jobs, shard, false, !a.no_validate, !a.no_figures);
}

int checked(const std::function<int()>& f) {
  std::signal(SIGINT, on_sigint);
  std::signal(SIGTERM, on_sigint);
  try {
    return f();
  } catch (const BadInput& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const config::Error& e) {  // a sweep (study::SweepError) or a file it names
    spdlog::error("{}", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void register_study(CLI::App& root, Registry& reg) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* sub = root.add_subcommand("study", "Sweep delay, jitter and loss (and any parameter): margins, figures, report.md");
  sub->add_option("sweep", a->sweep, "sweep YAML (e.g. deploy/studies/default.yaml)");
  sub->add_option("--out,-o", a->out, "study folder (points/ cache, study.json, figures/, report.md)");
  sub->add_option("-j,--jobs", a->jobs, "points computed in parallel (one core each)")->capture_default_str();
  sub->add_option("--shard", a->shard, "I/N: compute every N-th grid point (I = 0..N-1) and stop; join with `merge`");
  sub->add_flag("--no-validate", a->no_validate, "skip the validate: points (dcalnet launch lockstep + realtime)");
  sub->add_flag("--no-figures", a->no_figures, "do not draw the PNG figures");
  sub->footer(std::string(kExitCodeHelp) +
              " A second run into the same --out computes nothing it has (content-hash cache).");
  CLI::App* merge = sub->add_subcommand("merge", "Join shard folders into one study and finish it (margins, report)");
  merge->add_option("dirs", a->merge_dirs, "shard folders (the first is the output unless --out)")->required();
  merge->add_option("--out,-o", a->out, "study folder to write (default: the first shard folder)");
  merge->add_option("-j,--jobs", a->jobs, "parallel points")->capture_default_str();
  merge->add_option("--shard", a->shard, "I/N: refine every N-th margin only (a sharded second pass)");
  merge->add_flag("--no-validate", a->no_validate, "skip the validate: points");
  merge->add_flag("--no-figures", a->no_figures, "do not draw figures");
  reg.push_back({sub, [a, merge] {
                   return checked([&] { return merge->parsed() ? run_merge(*a) : run_study(*a); });
                 }});
}

}  // namespace dcalnet::cli
