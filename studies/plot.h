// Figures drawn by gnuplot (Debian's gnuplot-nox), run as a child process on
// a generated script and data files in a scratch directory. The SVG terminal
// with a fixed font and size is used: its output holds no date or path and is
// byte-identical run to run (pngcairo is too, but depends on the installed
// fonts' rasterisation; SVG is text and diffs cleanly).
//
//   PlotSpec spec{"fig5", "plot 'r2.dat' using 1:2 with points title 'R^2'", {{"r2.dat", text}}};
//   std::string svg = Plotter().Render(spec);
#pragma once

#include <string>
#include <vector>

namespace softik {

struct PlotData {
  std::string file_name;  // plain name, no directories ("r2.dat")
  std::string contents;
};

struct PlotSpec {
  std::string name;             // for messages ("fig5")
  std::string script;           // gnuplot commands after the terminal and output lines
  std::vector<PlotData> data;   // files the script reads, by their plain names
  int width_px = 800;
  int height_px = 560;
};

struct PlotterOptions {
  std::string gnuplot = "gnuplot";  // executable, looked up on PATH
  std::string font = "DejaVu Sans,12";
  bool IsValid(std::string* error) const;
};

class Plotter {
 public:
  explicit Plotter(PlotterOptions options = {});
  // Runs gnuplot on `spec` and returns the SVG text. Throws a runtime Error
  // naming the figure and gnuplot's first error line if gnuplot cannot be run,
  // fails, or writes no SVG.
  std::string Render(const PlotSpec& spec) const;
  // "gnuplot 5.4 patchlevel 4", or a runtime Error if it cannot be run.
  std::string Version() const;

 private:
  PlotterOptions options_;
};

// Text of a gnuplot string literal: single-quoted, quotes doubled.
std::string GnuplotQuote(const std::string& text);

}  // namespace softik
