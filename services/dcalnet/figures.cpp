#include "figures.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <mutex>
#include <sstream>

extern char** environ;

namespace dcalnet::cli {

namespace {

int run_process(const std::vector<std::string>& argv_s) {
  std::vector<char*> argv;
  for (const auto& a : argv_s) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  // gnuplot's chatter goes nowhere; its errors still reach our stderr.
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string terminal_line() {
  static std::string term;
  static std::once_flag once;
  std::call_once(once, [] {
    // pngcairo draws anti-aliased lines; plain png (libgd) is the fallback.
    const std::filesystem::path probe =
        std::filesystem::temp_directory_path() / ("dcalnet-gp-probe-" + std::to_string(getpid()));
    { std::ofstream(probe) << "set terminal pngcairo\n"; }
    term = run_process({"gnuplot", probe.string()}) == 0
               ? "set terminal pngcairo size 1100,620 enhanced font 'Sans,11' linewidth 1.2"
               : "set terminal png size 1100,620";
    std::filesystem::remove(probe);
  });
  return term;
}

std::string q(const std::filesystem::path& p) {
  std::string s = p.string(), out = "'";
  for (char c : s) out += (c == '\'') ? std::string("''") : std::string(1, c);
  return out + "'";
}

long count_rows(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  long n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n > 0 ? n - 1 : 0;
}

}  // namespace

bool gnuplot_available() {
  static const bool ok = [] { return run_process({"gnuplot", "--version"}) == 0; }();
  return ok;
}

bool run_gnuplot(const std::filesystem::path& script_path, const std::string& script) {
  {
    std::ofstream out(script_path);
    out << script;
    if (!out) {
      spdlog::warn("cannot write {}", script_path.string());
      return false;
    }
  }
  const int rc = run_process({"gnuplot", script_path.string()});
  if (rc != 0) spdlog::warn("gnuplot failed ({}) on {}", rc, script_path.string());
  return rc == 0;
}

FigureSet draw_run_figures(const std::filesystem::path& run_dir,
                           const std::filesystem::path& out_dir, const std::string& prefix,
                           const std::string& title) {
  FigureSet fs;
  const auto csv = run_dir / "timeseries.csv";
  if (!gnuplot_available() || !std::filesystem::exists(csv)) return fs;
  std::filesystem::create_directories(out_dir);
  // ≤ ~6000 points a curve: enough for the eye, fast for gnuplot.
  const long every = std::max(1L, count_rows(csv) / 6000);
  const std::string head = terminal_line() +
                           "\nset datafile separator ','\nset grid\nset key outside right top\n"
                           "set xlabel 't [s]'\n";
  const std::string ev = " every " + std::to_string(every) + "::1 ";
  struct Fig {
    const char* name;
    std::string body;
    std::filesystem::path* slot;
  };
  std::vector<Fig> figs = {
      // Actual first, desired on top (dashed): the paper's "--- desired; — actual".
      {"pos2",
       "set title '" + title + ": position of axis 2'\nset ylabel 'x_{p2} [rad]'\nplot " + q(csv) +
           ev + "using 1:3 with lines lw 1.5 lc rgb '#1f77b4' title 'actual x_{p2}', '' " + ev +
           "using 1:7 with lines dt 2 lw 2.5 lc rgb '#000000' title 'desired x_{d2}'\n",
       &fs.position},
      {"vel2",
       "set title '" + title + ": velocity of axis 2'\nset ylabel 'x_{v2} [rad/s]'\nplot " + q(csv) +
           ev + "using 1:5 with lines lw 1.2 lc rgb '#d62728' title 'actual x_{v2}', '' " + ev +
           "using 1:9 with lines dt 2 lw 2.5 lc rgb '#000000' title 'desired v_{d2}'\n",
       &fs.velocity},
      {"theta",
       "set title '" + title + ": parameter estimates'\nset ylabel '{/Symbol Q} [kg m^2]'\nplot " +
           q(csv) + ev + "using 1:10 with lines lw 1.8 lc rgb '#1f77b4' title 'estimate {/Symbol Q}_1', '' " +
           ev + "using 1:11 with lines lw 1.8 lc rgb '#d62728' title 'estimate {/Symbol Q}_2', '' " + ev +
           "using 1:12 with lines lw 1.8 lc rgb '#2ca02c' title 'estimate {/Symbol Q}_3', '' " + ev +
           "using 1:13 with lines dt 2 lw 1.5 lc rgb '#1f77b4' title '{/Symbol Q}_1 true', '' " + ev +
           "using 1:14 with lines dt 2 lw 1.5 lc rgb '#d62728' title '{/Symbol Q}_2 true', '' " + ev +
           "using 1:15 with lines dt 2 lw 1.5 lc rgb '#2ca02c' title '{/Symbol Q}_3 true'\n",
       &fs.theta},
  };
  for (auto& f : figs) {
    const auto png = out_dir / (prefix + f.name + ".png");
    const std::string script = head + "set output " + q(png) + "\n" + f.body + "unset output\n";
    if (run_gnuplot(out_dir / (prefix + f.name + ".gp"), script)) *f.slot = png;
  }
  return fs;
}

bool draw_curves(const std::filesystem::path& png, const std::string& title,
                 const std::string& ylabel, const std::vector<Curve>& curves, bool logy,
                 const std::string& extra) {
  if (!gnuplot_available() || curves.empty()) return false;
  std::ostringstream s;
  s << terminal_line() << "\nset datafile separator ','\nset grid\nset key outside right top\n"
    << "set xlabel 't [s]'\nset ylabel '" << ylabel << "'\nset title '" << title << "'\n";
  if (logy) s << "set logscale y\nset format y '10^{%T}'\n";
  s << extra << "\nset output " << q(png) << "\nplot ";
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const auto& c = curves[i];
    s << (i ? ", " : "");
    if (c.file.empty()) {
      s << c.expr;
    } else {
      const long every = std::max(1L, count_rows(c.file) / 6000);
      s << q(c.file) << " every " << every << "::1 using " << c.cols;
    }
    s << " with " << c.style << " title '" << c.title << "'";
  }
  s << "\nunset output\n";
  auto script_path = png;
  script_path.replace_extension(".gp");
  return run_gnuplot(script_path, s.str());
}

}  // namespace dcalnet::cli
