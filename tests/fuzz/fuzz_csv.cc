// libFuzzer harness for the CSV reader (core/csv.h) and the samples and
// targets readers built on it (core/dataset.h): any bytes give a table or an
// input Error naming the file; every field of a table reads as a number or an
// input Error; samples that were read write back and read again unchanged.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/csv.h"
#include "core/dataset.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace softik;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz::ExpectInputErrorsOnly([&] {
    const CsvTable t = CsvTable::Parse("fuzz.csv", text);
    for (const std::string& name : t.header()) {
      fuzz::ExpectInputErrorsOnly([&] { t.Require(name); });
    }
    for (const CsvTable::Row& row : t.rows()) {
      if (row.fields.size() != t.header().size() || row.cols.size() != row.fields.size()) {
        fuzz::Fail("a row's field count differs from the header's");
      }
      for (int c = 0; c < static_cast<int>(row.fields.size()); ++c) {
        fuzz::ExpectInputErrorsOnly([&] { t.Number(row, c); });
        fuzz::ExpectInputErrorsOnly([&] { t.Integer(row, c); });
      }
    }
  });
  const std::string path = fuzz::ScratchFile(text, "samples.csv");
  fuzz::ExpectInputErrorsOnly([&] {
    const SampleFile samples = ReadSamples(path);
    const std::string once = FormatSamples(samples);
    const std::string again_path = fuzz::ScratchFile(once, "samples.csv");
    std::string twice;
    try {
      twice = FormatSamples(ReadSamples(again_path));
    } catch (const Error& e) {
      fuzz::Fail(std::string("samples as written do not read back: ") + e.what());
    }
    if (once != twice) fuzz::Fail("samples do not read back as written:\n" + once + "\n--\n" + twice);
  });
  fuzz::ExpectInputErrorsOnly([&] { ReadTargets(fuzz::ScratchFile(text, "samples.csv")); });
  return 0;
}
