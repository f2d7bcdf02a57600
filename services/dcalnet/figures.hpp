#pragma once
// Figures of a run folder with gnuplot (pngcairo, or png when cairo is missing), in the layout of
// the paper's section 4: axis-2 position and velocity against desired, Θ̂ against Θ.
#include <filesystem>
#include <string>
#include <vector>

namespace dcalnet::cli {

/// True when `gnuplot` can be run (checked once).
bool gnuplot_available();

/// Runs gnuplot on `script` (written to `script_path` first); false (and a warning) on failure.
bool run_gnuplot(const std::filesystem::path& script_path, const std::string& script);

struct FigureSet {
  std::filesystem::path position, velocity, theta;  ///< empty when not drawn
};

/// Draws <out_dir>/<prefix>pos2.png, …vel2.png, …theta.png from <run_dir>/timeseries.csv.
/// `title` heads every figure (e.g. "case 2, DCAL").
FigureSet draw_run_figures(const std::filesystem::path& run_dir,
                           const std::filesystem::path& out_dir, const std::string& prefix,
                           const std::string& title);

/// One curve of a comparison plot: gnuplot's `using cols` of `file` (a CSV with a header), or,
/// when `file` is empty, the gnuplot expression `expr` of x (e.g. "2.8*exp(-5*x)").
struct Curve {
  std::filesystem::path file;
  std::string cols = "1:2";
  std::string expr;
  std::string title;
  std::string style = "lines lw 1.5";
};

/// A generic plot (log-scale y when `logy`) into `png`.
bool draw_curves(const std::filesystem::path& png, const std::string& title,
                 const std::string& ylabel, const std::vector<Curve>& curves, bool logy = false,
                 const std::string& extra = "");

}  // namespace dcalnet::cli
