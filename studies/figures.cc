#include "studies/figures.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/csv.h"
#include "core/error.h"

namespace softik {
namespace {

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                "#8c564b", "#e377c2", "#17becf"};
std::string Colour(std::size_t i) { return kColours[i % (sizeof(kColours) / sizeof(*kColours))]; }


const char* kCommon =
    "set grid lc rgb '#dddddd'\n"
    "set border lc rgb '#444444'\n"
    "set key box opaque\n";

std::string Q(const std::string& s) { return GnuplotQuote(s); }

void RequireNonEmpty(bool ok, const std::string& figure) {
  if (!ok) throw RuntimeError(figure + ": no data to plot");
}

}  // namespace

std::vector<int> LossIterations(std::size_t history_size, int iterations) {
  std::vector<int> out;
  for (std::size_t k = 0; k < history_size; ++k) {
    int it = static_cast<int>(10 * k);
    if (k + 1 == history_size && k > 0) it = std::min(it, iterations);
    out.push_back(it);
  }
  return out;
}

PlotSpec MakeFig5(const std::vector<SweepRunResult>& sweep) {
  std::map<std::string, std::map<int, std::vector<double>>> groups;
  for (const auto& r : sweep) groups[r.spec.trainer][r.spec.hidden].push_back(r.test.r2);
  RequireNonEmpty(!groups.empty(), "fig5");
  PlotSpec spec;
  spec.name = "fig5";
  const double width = 0.8 / static_cast<double>(groups.size());
  double lowest_q1 = 1.0;
  int h_min = 1 << 30, h_max = -(1 << 30);
  std::string plot = "plot ";
  std::size_t g = 0;
  for (const auto& [trainer, by_hidden] : groups) {
    std::string text = "# hidden min q1 median q3 max mean n\n";
    const double offset = (static_cast<double>(g) - 0.5 * static_cast<double>(groups.size() - 1)) * width;
    bool any = false;
    for (const auto& [hidden, r2] : by_hidden) {
      const Summary5 s = Summarise(r2);
      if (s.n == 0) continue;
      any = true;
      lowest_q1 = std::min(lowest_q1, s.q1);
      h_min = std::min(h_min, hidden);
      h_max = std::max(h_max, hidden);
      text += FormatDouble(hidden + offset) + " " + FormatDouble(s.min) + " " + FormatDouble(s.q1) + " " + FormatDouble(s.median) +
              " " + FormatDouble(s.q3) + " " + FormatDouble(s.max) + " " + FormatDouble(s.mean) + " " + std::to_string(s.n) +
              "\n";
    }
    if (!any) continue;
    const std::string file = "r2_" + trainer + ".dat";
    spec.data.push_back({file, text});
    const std::string c = Colour(g);
    if (plot.size() > 5) plot += ", \\\n     ";
    plot += Q(file) + " using 1:3:2:6:5 with candlesticks whiskerbars lc rgb '" + c +
            "' fs solid 0.25 title " + Q(trainer + ": quartiles, min-max") + ", \\\n     " +
            Q(file) + " using 1:4:4:4:4 with candlesticks lc rgb '" + c + "' lw 2 notitle, \\\n     " +
            Q(file) + " using 1:7 with points pt 7 ps 0.8 lc rgb '" + c + "' title " +
            Q(trainer + ": mean") + ", \\\n     " + Q(file) +
            " using 1:4 with points pt 2 ps 1.2 lc rgb '" + c + "' title " +
            Q(trainer + ": median");
    ++g;
  }
  RequireNonEmpty(g > 0, "fig5");
  // Keep the boxes readable: runs far below the lowest quartile are clipped.
  const double span = std::max(1.0 - lowest_q1, 0.02);
  const double y_lo = std::max(lowest_q1 - 0.5 * span, -1.0);
  spec.script = std::string(kCommon) +
                "set title 'Fig. 5: test R^2 over repeated trainings per hidden size'\n"
                "set xlabel 'neurons in the hidden layer'\nset ylabel 'R^2 on the test rows'\n"
                "set boxwidth " + FormatDouble(width * 0.8) + "\n"
                "set xrange [" + FormatDouble(h_min - 0.6) + ":" + FormatDouble(h_max + 0.6) + "]\n"
                "set xtics 1\n"
                "set yrange [" + FormatDouble(y_lo) + ":" + FormatDouble(1.0 + 0.02 * span) + "]\n"
                "set key bottom right\n" + plot + "\n";
  return spec;
}

PlotSpec MakeFig6a(const std::vector<SweepRunResult>& sweep) {
  PlotSpec spec;
  spec.name = "fig6a";
  std::string plot = "plot ";
  std::size_t n = 0;
  for (const auto& r : sweep) {
    if (r.spec.repeat != 0) continue;  // one curve per setting
    std::string text = "# iteration loss\n";
    const auto its = LossIterations(r.trained.loss_history.size(), r.trained.iterations);
    bool any = false;
    for (std::size_t k = 0; k < its.size(); ++k) {
      const double l = r.trained.loss_history[k];
      if (!std::isfinite(l) || l <= 0.0 || l > 1e12) continue;
      text += std::to_string(its[k]) + " " + FormatDouble(l) + "\n";
      any = true;
    }
    if (!any) continue;
    const std::string file = "loss_" + std::to_string(r.spec.index) + ".dat";
    spec.data.push_back({file, text});
    const std::string title = r.spec.trainer == "gd" ? "gd, lr = " + FormatDouble(r.spec.lr)
                                                     : r.spec.trainer + " (no learning rate)";
    if (n > 0) plot += ", \\\n     ";
    plot += Q(file) + " using 1:2 with linespoints pt 7 ps 0.4 lw 1.5 lc rgb '" + Colour(n) +
            "'" + (r.spec.trainer == "gd" ? "" : " dt 2") + " title " + Q(title);
    ++n;
  }
  RequireNonEmpty(n > 0, "fig6a");
  spec.script = std::string(kCommon) +
                "set title 'Fig. 6a: training loss for each learning rate'\n"
                "set xlabel 'iteration'\nset ylabel 'training MSE (standardised)'\n"
                "set logscale y\nset format y '%g'\nset key top right\n" + plot + "\n";
  return spec;
}

PlotSpec MakeFig6b(const SweepRunResult& chosen, double goal_mse) {
  PlotSpec spec;
  spec.name = "fig6b";
  std::string text = "# iteration loss\n";
  const auto its = LossIterations(chosen.trained.loss_history.size(), chosen.trained.iterations);
  bool any = false;
  for (std::size_t k = 0; k < its.size(); ++k) {
    const double l = chosen.trained.loss_history[k];
    if (!std::isfinite(l) || l <= 0.0) continue;
    text += std::to_string(its[k]) + " " + FormatDouble(l) + "\n";
    any = true;
  }
  RequireNonEmpty(any, "fig6b");
  spec.data.push_back({"loss.dat", text});
  const std::string who = chosen.spec.trainer == "gd"
                              ? "gd, lr = " + FormatDouble(chosen.spec.lr)
                              : chosen.spec.trainer;
  std::string plot = "plot 'loss.dat' using 1:2 with linespoints pt 7 ps 0.5 lw 1.5 lc rgb '" +
                     Colour(0) + "' title " + Q(who + ", every 10 iterations");
  if (goal_mse > 0.0) {
    plot += ", \\\n     " + FormatDouble(goal_mse) + " with lines dt 2 lw 1.5 lc rgb '" + Colour(1) +
            "' title " + Q("goal " + FormatDouble(goal_mse));
  }
  spec.script = std::string(kCommon) +
                "set title " + Q("Fig. 6b: convergence of the chosen training (" + who + ", 3-" +
                                 std::to_string(chosen.spec.hidden) + "-3)") + "\n"
                "set xlabel 'iteration'\nset ylabel 'training MSE (standardised)'\n"
                "set logscale y\nset format y '%g'\nset key top right\n" + plot + "\n";
  return spec;
}

PlotSpec MakeFig7(const std::vector<ModelFigureData>& models, const PressureLimits& limits) {
  RequireNonEmpty(!models.empty(), "fig7");
  PlotSpec spec;
  spec.name = "fig7";
  const int cols = models.size() > 1 ? 2 : 1;
  const int rows = static_cast<int>((models.size() + 1) / static_cast<std::size_t>(cols));
  spec.width_px = 500 * cols;
  spec.height_px = 460 * rows;
  const double lo = limits.min_kpa - 0.05 * limits.span_kpa();
  const double hi = limits.max_kpa + 0.05 * limits.span_kpa();
  std::string script = std::string(kCommon) + "set multiplot layout " + std::to_string(rows) +
                       "," + std::to_string(cols) +
                       " title 'Fig. 7: predicted against true pressures on the test rows'\n"
                       "set xrange [" + FormatDouble(lo) + ":" + FormatDouble(hi) + "]\nset yrange [" + FormatDouble(lo) +
                       ":" + FormatDouble(hi) + "]\nset size ratio -1\n"
                       "set xlabel 'true pressure (kPa)'\nset ylabel 'predicted pressure (kPa)'\n"
                       "set key top left\n";
  for (std::size_t m = 0; m < models.size(); ++m) {
    RequireNonEmpty(!models[m].eval.empty(), "fig7 (" + models[m].model + ")");
    std::string text = "# true1 pred1 true2 pred2 true3 pred3\n";
    for (const EvalRow& r : models[m].eval) {
      for (int c = 0; c < 3; ++c) {
        text += FormatDouble(r.true_kpa[c]) + " " + FormatDouble(r.predicted.pressures_kpa[c]) + (c < 2 ? " " : "\n");
      }
    }
    const std::string file = "eval_" + std::to_string(m) + ".dat";
    spec.data.push_back({file, text});
    script += "set title " + Q(models[m].model) + "\nplot x with lines lc rgb '#888888' dt 2 title 'ideal'";
    for (int c = 0; c < 3; ++c) {
      script += ", \\\n     " + Q(file) + " using " + std::to_string(2 * c + 1) + ":" +
                std::to_string(2 * c + 2) + " with points pt " + std::to_string(4 + 2 * c) +
                " ps 0.7 lc rgb '" + Colour(static_cast<std::size_t>(c)) + "' title " +
                Q("chamber " + std::to_string(c + 1));
    }
    script += "\n";
  }
  spec.script = script + "unset multiplot\n";
  return spec;
}

PlotSpec MakeFig9(const std::vector<double>& data_p, const std::vector<double>& data_l,
                  const std::vector<double>& curve_p, const std::vector<double>& curve_l,
                  const std::string& fit_label) {
  RequireNonEmpty(!data_p.empty() && data_p.size() == data_l.size() && !curve_p.empty() &&
                      curve_p.size() == curve_l.size(),
                  "fig9");
  PlotSpec spec;
  spec.name = "fig9";
  std::string d = "# pressure_kpa length_mm\n", c = d;
  for (std::size_t i = 0; i < data_p.size(); ++i) d += FormatDouble(data_p[i]) + " " + FormatDouble(data_l[i]) + "\n";
  for (std::size_t i = 0; i < curve_p.size(); ++i) c += FormatDouble(curve_p[i]) + " " + FormatDouble(curve_l[i]) + "\n";
  spec.data = {{"data.dat", d}, {"fit.dat", c}};
  spec.script = std::string(kCommon) +
                "set title 'Fig. 9: elongation under equal pressures and the fitted law'\n"
                "set xlabel 'pressure in every chamber (kPa)'\nset ylabel 'length (mm)'\n"
                "set key top left\n"
                "plot 'data.dat' using 1:2 with points pt 7 ps 0.7 lc rgb '" + Colour(0) +
                "' title 'measured', \\\n     'fit.dat' using 1:2 with lines lw 2 lc rgb '" +
                Colour(1) + "' title " + Q(fit_label) + "\n";
  return spec;
}

PlotSpec MakeFig10(const ModelFigureData& model) {
  RequireNonEmpty(!model.run.empty(), "fig10 (" + model.model + ")");
  PlotSpec spec;
  spec.name = "fig10-" + model.model;
  spec.width_px = 1350;
  spec.height_px = 480;
  std::string text = "# k tx ty tz p1 p2 p3 mx my mz\n";
  for (std::size_t k = 0; k < model.run.size(); ++k) {
    const RunRow& r = model.run[k];
    text += std::to_string(k + 1) + " " + FormatDouble(r.target_mm[0]) + " " + FormatDouble(r.target_mm[1]) + " " +
            FormatDouble(r.target_mm[2]) + " " + FormatDouble(r.commanded_kpa[0]) + " " + FormatDouble(r.commanded_kpa[1]) +
            " " + FormatDouble(r.commanded_kpa[2]) + " " + FormatDouble(r.measured_mm[0]) + " " +
            FormatDouble(r.measured_mm[1]) + " " + FormatDouble(r.measured_mm[2]) + "\n";
  }
  spec.data.push_back({"run.dat", text});
  const std::string t = "lc rgb '" + Colour(0) + "'", m = "lc rgb '" + Colour(1) + "'";
  spec.script =
      std::string(kCommon) +
      "set multiplot layout 1,3 title " + Q("Fig. 10: the figure-8 driven with " + model.model) +
      "\n"
      "set title 'input pressures'\nset xlabel 'waypoint'\nset ylabel 'pressure (kPa)'\n"
      "set key below horizontal\n"
      "plot 'run.dat' using 1:5 with linespoints pt 4 ps 0.5 lc rgb '" + Colour(0) +
      "' title 'p1', \\\n     'run.dat' using 1:6 with linespoints pt 6 ps 0.5 lc rgb '" +
      Colour(1) + "' title 'p2', \\\n     'run.dat' using 1:7 with linespoints pt 8 ps 0.5 lc rgb '" +
      Colour(2) + "' title 'p3'\n"
      "set key below horizontal\n"
      "set size ratio -1\n"
      "set title 'top view'\nset xlabel 'x (mm)'\nset ylabel 'y (mm)'\n"
      "plot 'run.dat' using 2:3 with linespoints pt 7 ps 0.5 " + t +
      " title 'target', \\\n     'run.dat' using 8:9 with linespoints pt 6 ps 0.6 " + m +
      " title 'reached'\n"
      "set size noratio\n"
      "set yrange [*:*] reverse\n"
      "set title 'side view (hanging: +z down)'\nset xlabel 'x (mm)'\nset ylabel 'z (mm)'\n"
      "plot 'run.dat' using 2:4 with linespoints pt 7 ps 0.5 " + t +
      " title 'target', \\\n     'run.dat' using 8:10 with linespoints pt 6 ps 0.6 " + m +
      " title 'reached'\n"
      "unset multiplot\n";
  return spec;
}

PlotSpec MakeFig11(const std::vector<ModelFigureData>& models) {
  RequireNonEmpty(!models.empty(), "fig11");
  PlotSpec spec;
  spec.name = "fig11";
  std::string plot = "plot ";
  for (std::size_t m = 0; m < models.size(); ++m) {
    RequireNonEmpty(!models[m].run.empty(), "fig11 (" + models[m].model + ")");
    std::string text = "# waypoint error_mm\n";
    for (std::size_t k = 0; k < models[m].run.size(); ++k) {
      text += std::to_string(k + 1) + " " + FormatDouble(models[m].run[k].error_mm) + "\n";
    }
    const std::string file = "err_" + std::to_string(m) + ".dat";
    spec.data.push_back({file, text});
    if (m > 0) plot += ", \\\n     ";
    plot += Q(file) + " using 1:2 with linespoints pt 7 ps 0.5 lw 1.5 lc rgb '" + Colour(m) +
            "' title " + Q(models[m].model);
  }
  spec.script = std::string(kCommon) +
                "set title 'Fig. 11: position error along the figure-8'\n"
                "set xlabel 'waypoint'\nset ylabel 'distance from target to tip (mm)'\n"
                "set yrange [0:*]\nset key top left\n" + plot + "\n";
  return spec;
}

}  // namespace softik
