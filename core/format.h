// Numbers as softik writes them, in one place:
//  - FormatDouble: the shortest text that reads back as the same double
//    (CSV fields, model files, JSON text): "0.1", "200", "-1e-05";
//  - Fixed: a fixed number of decimals for reports and summaries: "5.17",
//    "n/a" for NaN or infinity, never "-0.00";
//  - JsonDouble: a double for JSON output, null when not finite (JSON has
//    no NaN or infinity).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

namespace softik {

std::string FormatDouble(double value);
std::string Fixed(double value, int decimals);
nlohmann::ordered_json JsonDouble(double value);

}  // namespace softik
