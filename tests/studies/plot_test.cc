#include "studies/plot.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "studies/figures.h"

namespace softik {
namespace {

PlotSpec Simple() {
  PlotSpec s;
  s.name = "simple";
  s.data = {{"xy.dat", "0 0\n1 1\n2 4\n"}};
  s.script = "plot 'xy.dat' using 1:2 with linespoints title 'squares'\n";
  return s;
}

TEST(Plot, GnuplotSvgIsByteReproducible) {
  const Plotter p;
  const std::string a = p.Render(Simple());
  const std::string b = p.Render(Simple());
  EXPECT_EQ(a, b);
  EXPECT_NE(a.find("<svg"), std::string::npos);
  EXPECT_NE(a.find("squares"), std::string::npos);
  EXPECT_EQ(a.find("/tmp"), std::string::npos);  // no scratch paths leak in
  EXPECT_NE(p.Version().find("gnuplot"), std::string::npos);
}

TEST(Plot, GnuplotFailuresAreReported) {
  PlotSpec s = Simple();
  s.script = "plot 'missing.dat' using 1:2\n";
  try {
    Plotter().Render(s);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_status(), 1);
    EXPECT_NE(std::string(e.what()).find("simple"), std::string::npos) << e.what();
  }
  s = Simple();
  s.data[0].file_name = "../escape.dat";
  EXPECT_THROW(Plotter().Render(s), Error);
  PlotterOptions o;
  o.gnuplot = "softik-no-such-gnuplot";
  try {
    Plotter(o).Render(Simple());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot run"), std::string::npos) << e.what();
  }
}

TEST(Plot, PaperFiguresRender) {
  std::vector<SweepRunResult> sweep;
  for (int h = 3; h <= 5; ++h) {
    for (const char* t : {"lm", "gd"}) {
      for (int r = 0; r < 4; ++r) {
        SweepRunResult x;
        x.spec.hidden = h;
        x.spec.trainer = t;
        x.spec.repeat = r;
        x.spec.lr = 0.01 * (r + 1);
        x.spec.index = sweep.size();
        x.test.r2 = 0.9 + 0.01 * h + 0.005 * r;
        x.trained.iterations = 25;
        x.trained.loss_history = {1.0, 0.1, 0.05, 0.04};
        sweep.push_back(x);
      }
    }
  }
  ModelFigureData m;
  m.model = "bp";
  for (int k = 0; k < 5; ++k) {
    RunRow r;
    r.target_mm = Vec3(k, -k, 200);
    r.measured_mm = Vec3(k + 0.5, -k, 201);
    r.commanded_kpa = Vec3(10 * k, 20, 30);
    r.error_mm = 1.1;
    m.run.push_back(r);
    EvalRow e;
    e.true_kpa = Vec3(40 * k, 0, 80);
    e.predicted.pressures_kpa = Vec3(40 * k + 3, 1, 78);
    m.eval.push_back(e);
  }
  const Plotter p;
  const std::vector<PlotSpec> specs = {
      MakeFig5(sweep), MakeFig6a(sweep), MakeFig6b(sweep[0], 0.01),
      MakeFig7({m, m}, PressureLimits{}), MakeFig9({0, 100, 200}, {210, 220, 235}, {0, 200}, {210, 235}, "fit"),
      MakeFig10(m), MakeFig11({m})};
  for (const PlotSpec& s : specs) {
    SCOPED_TRACE(s.name);
    const std::string svg = p.Render(s);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
  }
  EXPECT_EQ(LossIterations(4, 25), (std::vector<int>{0, 10, 20, 25}));
  EXPECT_EQ(LossIterations(3, 20), (std::vector<int>{0, 10, 20}));
  EXPECT_THROW(MakeFig11({}), Error);
}

}  // namespace
}  // namespace softik
