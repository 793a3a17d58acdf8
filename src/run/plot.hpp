// `oops plot`: per-task charts of a run directory, drawn by gnuplot (Debian's gnuplot-nox).
#pragma once

#include <string>
#include <vector>

namespace oops {

struct Plot {
  std::string file;     // path of the PNG
  std::string caption;  // what it shows, one sentence
};

// Draws the run in `dir` (its summary.json) as PNG files in dir/plots/: search.png (the phase T
// and the programs tested per task), time.png (time units and wall seconds per task) and, where
// the domain reports distances (result keys ending in "_m"), distance.png, or else results.png
// with its other numeric results (e.g. Hanoi's moves); none for a domain without such results.
// Also leaves the data (tasks.tsv) and the gnuplot script (plots.gp) there. Draws into a
// temporary folder first, so a failure leaves earlier plots as they were. Throws Error if the
// summary is unusable, gnuplot is not installed, or gnuplot fails.
std::vector<Plot> write_plots(const std::string& dir);

}  // namespace oops
