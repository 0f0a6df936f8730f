// softik collect elongation|grid (CLI.md): runs a collection protocol
// (hw/collect.h) on the rig chosen by --rig and writes the samples file
// atomically (DATA.md).
#include <cstdint>
#include <memory>
#include <string>

#include "app/cli_common.h"
#include "app/commands.h"
#include "core/csv.h"
#include "core/dataset.h"
#include "core/error.h"
#include "core/file_util.h"
#include "hw/collect.h"
#include "hw/rig_factory.h"
#include "hw/sample_journal.h"

namespace softik::app {
namespace {

struct CollectArgs {
  std::string out;
  RigArgs rig;
  std::uint64_t seed = 1;
  bool resume = false;
  int repeats = 5;
  double step_kpa = 20.0;
  std::string levels = "0:200:40";
};

void AddRigOptions(CLI::App* cmd, CollectArgs* a) {
  cmd->add_option("--out", a->out, "samples file to write (CSV, DATA.md)")->required();
  AddRigArgs(cmd, &a->rig, true);
  cmd->add_option("--repeats", a->repeats, "measurements of each point (passes)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_flag("--resume", a->resume,
                "resumable: rows go to OUT.partial as measured; run again to continue after a stop");
  AddSeedOption(cmd, &a->seed);
}

std::unique_ptr<Rig> OpenRig(const CollectArgs& a) {
  CheckOutputFile("--out", a.out, {{"--rig-config", a.rig.rig_config}, {"--cameras", a.rig.cameras}});
  return MakeRig(MakeRigOptions(a.rig, a.seed));
}

// Collects with `collect` (a CollectElongation or CollectGrid call) into
// args.out: whole at the end, or through OUT.partial with --resume.
template <typename Collect>
void CollectInto(const CollectArgs& args, Collect collect) {
  std::unique_ptr<Rig> rig = OpenRig(args);
  if (!args.resume) {
    WriteSamples(args.out, collect(*rig, nullptr));
    return;
  }
  SampleJournal journal(args.out);
  collect(*rig, &journal);
  journal.Finish();
}

}  // namespace

void RegisterCollectCommands(CLI::App& app) {
  CLI::App* collect = app.add_subcommand("collect", "collect samples from a rig (CLI.md)");
  collect->require_subcommand(1);
  auto args = std::make_shared<CollectArgs>();

  CLI::App* elongation = collect->add_subcommand(
      "elongation", "equal pressures from the lower to the upper limit, 5 repetitions");
  AddRigOptions(elongation, args.get());
  elongation->add_option("--step", args->step_kpa, "pressure step, kPa")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  elongation->callback([args] {
    ElongationProtocol protocol;
    protocol.step_kpa = args->step_kpa;
    protocol.repeats = args->repeats;
    std::string error;
    if (!protocol.IsValid(&error)) throw InputError("collect elongation: " + error);
    // One level per step across the limits: at most 1000, like any protocol
    // a rig can run (a tiny --step would otherwise exhaust memory).
    const PressureLimits limits = ParseLimits(args->rig.limits, "--limits");
    if (limits.span_kpa() / protocol.step_kpa > 1000.0) {
      throw InputError("--step: " + FormatDouble(protocol.step_kpa) + " kPa gives more than 1000 levels across " +
                       limits.ToString() + " kPa");
    }
    CollectInto(*args, [&](Rig& rig, CollectSink* sink) {
      return CollectElongation(rig, protocol, sink);
    });
  });

  CLI::App* grid = collect->add_subcommand("grid", "the paper's pressure grid, in a fixed order");
  AddRigOptions(grid, args.get());
  grid->add_option("--levels", args->levels,
                   "levels MIN:MAX:STEP or a list a,b,c, kPa; not given: six evenly spaced "
                   "across the rig's limits (0:200:40 on 0:200)")
      ->capture_default_str();
  grid->callback([args, grid] {
    GridProtocol protocol;
    if (grid->count("--levels") > 0) protocol.levels_kpa = ParseLevels(args->levels, "--levels");
    protocol.repeats = args->repeats;
    CollectInto(*args, [&](Rig& rig, CollectSink* sink) { return CollectGrid(rig, protocol, sink); });
  });
}

}  // namespace softik::app
