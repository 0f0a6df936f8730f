// libFuzzer harness for the model-file loader (models/model_file.h), every
// kind: any bytes load as a model or give an input Error naming the file. A
// model that loads predicts pressures within its limits, and writes back to
// a file that loads and writes again byte for byte.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "fuzz_util.h"
#include "models/model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace softik;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::string path = fuzz::ScratchFile(text, "model.json");
  fuzz::ExpectInputErrorsOnly([&] {
    const LoadedModel loaded = LoadModel(path);
    const InverseModel& model = *loaded.model;
    const PressureLimits& limits = model.limits();
    const std::vector<Vec3> targets = {Vec3(0, 0, 210), Vec3(-20, 15, 195), Vec3(1e6, -1e6, 0)};
    for (const Prediction& p : model.PredictPath(targets)) {
      if (!p.pressures_kpa.allFinite() || !limits.Contains(p.pressures_kpa)) {
        fuzz::Fail("a prediction outside the model's limits");
      }
    }
    const std::string once = FormatModel(model, loaded.provenance);
    std::string twice;
    try {
      const LoadedModel again = LoadModel(fuzz::ScratchFile(once, "model.json"));
      twice = FormatModel(*again.model, again.provenance);
    } catch (const Error& e) {
      fuzz::Fail(std::string("a model as written does not load: ") + e.what());
    }
    if (once != twice) fuzz::Fail("a model does not write back as it was read:\n" + once + "\n--\n" + twice);
  });
  return 0;
}
