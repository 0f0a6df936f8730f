#include "studies/learn.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"
#include "models/model_file.h"
#include "studies/drive.h"
#include "studies/internal/staging.h"
#include "studies/plot.h"
#include "studies/report.h"

namespace softik {

namespace fs = std::filesystem;

bool LearnOptions::IsValid(std::string* error) const {
  if (rounds < 1 || rounds > 100) {
    *error = "learn: rounds must be in [1, 100]";
    return false;
  }
  if (measurements_per_waypoint < 1 || measurements_per_waypoint > 1000) {
    *error = "learn: measurements per waypoint must be in [1, 1000]";
    return false;
  }
  return true;
}

namespace {

LearnDrive DriveOnce(const std::string& name, const InverseModel& model, Rig& rig,
                     const std::vector<Vec3>& targets, const DriveOptions& options) {
  LearnDrive d;
  d.model = name;
  d.run = Drive(model, rig, targets, options);
  const DriveSummary s = SummariseDrive(d.run, rig.length_at_rest_mm());
  d.measured = s.measured;
  d.truth = s.truth;
  d.not_ok = s.not_ok;
  return d;
}

// The drive's waypoints as samples rows of pass `rep`.
void AppendRows(const std::vector<RunRow>& run, long rep, bool with_sensors, SampleFile* data) {
  for (const RunRow& r : run) {
    SampleRow row;
    row.pressures_kpa = r.commanded_kpa;
    row.tip_mm = r.measured_mm;
    if (with_sensors) row.measured_kpa = r.sensed_kpa;
    row.rep = rep;
    data->rows.push_back(row);
  }
}

// Writes the model file again with `data_path` as its provenance's data file
// (the trainer saw the work directory's path; the study names its own).
void NameTrainingData(const std::string& model_path, const std::string& data_path) {
  LoadedModel m = LoadModel(model_path);
  m.provenance.data_path = data_path;
  SaveModel(model_path, *m.model, m.provenance);
}

std::vector<std::string> RunComments(const std::string& what, const InverseModel& model, const Rig& rig,
                                     const std::vector<std::string>& comments) {
  std::vector<std::string> out = DriveComments(model, rig);
  out.push_back(what);
  out.insert(out.end(), comments.begin(), comments.end());
  return out;
}

nlohmann::ordered_json DriveJson(const LearnDrive& d) {
  nlohmann::ordered_json j = {{"model", d.model},
                              {"n", d.measured.n},
                              {"mean_mm", d.measured.mean_mm},
                              {"max_mm", d.measured.max_mm},
                              {"std_mm", d.measured.std_mm},
                              {"not_ok", d.not_ok}};
  if (d.truth) {
    j["true_mean_mm"] = d.truth->mean_mm;
    j["true_max_mm"] = d.truth->max_mm;
    j["true_std_mm"] = d.truth->std_mm;
  }
  return j;
}

std::string Mm(double v) { return Fixed(v, 3); }

std::string ErrorByRoundSvg(const LearnResult& r) {
  const bool truth = r.final_check.truth.has_value();
  std::ostringstream dat;
  // Models after 0 .. K rounds: the rounds' drives, then the final check.
  for (const LearnRound& round : r.rounds) {
    dat << round.round - 1 << " " << FormatDouble(round.drive.measured.mean_mm);
    if (truth) dat << " " << FormatDouble(round.drive.truth->mean_mm);
    dat << "\n";
  }
  dat << r.rounds.size() << " " << FormatDouble(r.final_check.measured.mean_mm);
  if (truth) dat << " " << FormatDouble(r.final_check.truth->mean_mm);
  dat << "\n";
  std::string script =
      "set xlabel 'rounds of learning'\nset ylabel 'mean position error along the targets, mm'\n"
      "set xtics 1\nset yrange [0:*]\nset key top right\nset grid\n"
      "plot 'error.dat' using 1:2 with linespoints pt 7 title 'measured'";
  if (truth) script += ", '' using 1:3 with linespoints pt 5 title 'true (noise-free tip)'";
  script += "\n";
  return Plotter().Render(PlotSpec{"error-by-round", script, {{"error.dat", dat.str()}}});
}

std::string ReportMarkdown(const LearnResult& r, const LearnInputs& in) {
  const bool truth = r.final_check.truth.has_value();
  std::ostringstream md;
  md << "# Self-improving learning\n\n"
     << "Started from " << in.start->name() << " (" << in.start->kind() << "), trained on "
     << in.data.rows.size() << " samples rows; " << r.rounds.size() << " rounds along "
     << in.targets_mm.size() << " targets on " << in.rig->Describe() << ". Each round drives the "
     << "targets with the current model, adds each waypoint's commanded pressures and measured tip to "
     << "the data, and retrains the same kind with the same options on all of it.\n\n"
     << "| round | model driven | mean, mm | max, mm |" << (truth ? " true mean, mm | true max, mm |" : "")
     << " not ok | rows trained on after |\n|---|---|---|---|" << (truth ? "---|---|" : "") << "---|---|\n";
  for (const LearnRound& round : r.rounds) {
    const LearnDrive& d = round.drive;
    md << "| " << round.round << " | " << d.model << " | " << Mm(d.measured.mean_mm) << " | "
       << Mm(d.measured.max_mm) << " |";
    if (truth) md << " " << Mm(d.truth->mean_mm) << " | " << Mm(d.truth->max_mm) << " |";
    md << " " << d.not_ok << " | " << round.rows << " |\n";
  }
  md << "\nAfter the rounds, both models driven again (noise neither was trained on):\n\n"
     << "| model | mean, mm | max, mm |" << (truth ? " true mean, mm | true max, mm |" : "")
     << " not ok |\n|---|---|---|" << (truth ? "---|---|" : "") << "---|\n";
  for (const LearnDrive* d : {&r.start_check, &r.final_check}) {
    md << "| " << d->model << " | " << Mm(d->measured.mean_mm) << " | " << Mm(d->measured.max_mm) << " |";
    if (truth) md << " " << Mm(d->truth->mean_mm) << " | " << Mm(d->truth->max_mm) << " |";
    md << " " << d->not_ok << " |\n";
  }
  md << "\nThe last model's " << (truth ? "true" : "measured") << " mean error is "
     << Fixed(r.Ratio(), 3) << "x the starting model's.\n\n"
     << "![Error by round](error-by-round.svg)\n";
  return md.str();
}

}  // namespace

void CheckLearnOutputs(const std::string& out_dir, int rounds,
                       const std::vector<std::pair<std::string, std::string>>& inputs) {
  std::error_code ec;
  if (!fs::is_directory(out_dir, ec)) return;  // a new directory holds no input
  for (const char* name : {"model.json", "learn.json", "report.md", "error-by-round.svg"}) {
    CheckOutputFile("--out", (fs::path(out_dir) / name).string(), inputs);
  }
  std::vector<fs::path> dirs = {fs::path(out_dir) / "check"};
  for (int k = 1; k <= rounds; ++k) dirs.push_back(fs::path(out_dir) / ("round-" + std::to_string(k)));
  for (const fs::path& dir : dirs) {
    const fs::path d = fs::weakly_canonical(dir, ec);
    for (const auto& [option, path] : inputs) {
      if (path.empty()) continue;
      const fs::path p = fs::weakly_canonical(path, ec);
      const auto mismatch = std::mismatch(d.begin(), d.end(), p.begin(), p.end());
      if (mismatch.first == d.end()) {
        throw InputError("--out: " + dir.string() + " would be replaced, and it holds " + option + " '" + path +
                         "'");
      }
    }
  }
}

std::string FormatLearnJson(const LearnResult& r) {
  nlohmann::ordered_json rounds = nlohmann::ordered_json::array();
  for (const LearnRound& round : r.rounds) {
    nlohmann::ordered_json j = DriveJson(round.drive);
    j["round"] = round.round;
    j["rows"] = round.rows;
    rounds.push_back(j);
  }
  const nlohmann::ordered_json j = {
      {"rounds", rounds},
      {"check", {{"start", DriveJson(r.start_check)}, {"final", DriveJson(r.final_check)}}},
      {"judged_on", r.final_check.truth ? "true_mean_mm" : "mean_mm"},
      {"ratio", r.Ratio()}};
  return j.dump(1) + "\n";
}

LearnResult RunLearning(const LearnInputs& in, const LearnOptions& options, const Retrain& retrain,
                        const std::function<void(const LearnRound&)>& on_round) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  if (in.start == nullptr || in.rig == nullptr) throw RuntimeError("learn: no model or rig");
  if (in.targets_mm.empty()) throw InputError("learn: no targets");
  if (in.data.rows.empty()) throw InputError("learn: no samples rows");
  Plotter().Version();  // fails now, not after the rounds, without gnuplot

  std::vector<std::string> subdirs = {"check"};
  for (int k = 1; k <= options.rounds; ++k) subdirs.push_back("round-" + std::to_string(k));
  paper_study::Staging staging(in.out_dir, subdirs);
  const std::string work = staging.path();

  const bool with_sensors = std::all_of(in.data.rows.begin(), in.data.rows.end(),
                                        [](const SampleRow& r) { return r.measured_kpa.has_value(); });
  DriveOptions drive;
  drive.measurements_per_waypoint = options.measurements_per_waypoint;
  drive.read_pressures = with_sensors;
  long rep = 0;
  for (const SampleRow& r : in.data.rows) rep = std::max(rep, r.rep.value_or(0));

  LearnResult result;
  SampleFile data = in.data;
  const InverseModel* current = in.start;
  std::unique_ptr<InverseModel> owned;
  for (int k = 1; k <= options.rounds; ++k) {
    const std::string dir = "round-" + std::to_string(k);
    LearnRound round;
    round.round = k;
    round.drive = DriveOnce(k == 1 ? "start" : "round-" + std::to_string(k - 1), *current, *in.rig,
                            in.targets_mm, drive);
    WriteRun(work + "/" + dir + "/run.csv", round.drive.run,
             RunComments("learn round " + std::to_string(k) + ": the model before it along the targets",
                         *current, *in.rig, in.comments));
    AppendRows(round.drive.run, rep + k, with_sensors, &data);
    data.comments.push_back("learn round " + std::to_string(k) + ": " +
                            std::to_string(round.drive.run.size()) +
                            " rows driven along the targets (rep " + std::to_string(rep + k) + ")");
    WriteSamples(work + "/" + dir + "/samples.csv", data);
    const auto t0 = std::chrono::steady_clock::now();
    owned = retrain(work + "/" + dir + "/samples.csv", work + "/" + dir + "/model.json");
    round.train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!owned) throw RuntimeError("learn: round " + std::to_string(k) + " trained no model");
    NameTrainingData(work + "/" + dir + "/model.json", dir + "/samples.csv");
    current = owned.get();
    round.rows = data.rows.size();
    result.rounds.push_back(round);
    if (on_round) on_round(result.rounds.back());
  }

  result.start_check = DriveOnce("start", *in.start, *in.rig, in.targets_mm, drive);
  result.final_check = DriveOnce("round-" + std::to_string(options.rounds), *current, *in.rig, in.targets_mm,
                                 drive);
  for (const LearnDrive* d : {&result.start_check, &result.final_check}) {
    const InverseModel& m = d == &result.start_check ? *in.start : *current;
    WriteRun(work + "/check/" + (d == &result.start_check ? "start" : "final") + ".csv", d->run,
             RunComments("learn check: " + d->model + " along the targets after the rounds", m, *in.rig,
                         in.comments));
  }
  const std::string last = "round-" + std::to_string(options.rounds) + "/model.json";
  std::error_code ec;
  fs::copy_file(work + "/" + last, work + "/model.json", ec);
  if (ec) throw RuntimeError("learn: cannot copy " + last + " to model.json: " + ec.message());
  WriteFileAtomic(work + "/error-by-round.svg", ErrorByRoundSvg(result));
  WriteFileAtomic(work + "/learn.json", FormatLearnJson(result));
  WriteFileAtomic(work + "/report.md", ReportMarkdown(result, in));
  staging.Commit({"learn.json", "report.md"});
  return result;
}

}  // namespace softik
