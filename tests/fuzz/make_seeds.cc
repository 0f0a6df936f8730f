// Writes the seed corpora of the fuzz harnesses into OUT/<target>/: files
// softik itself writes (samples, targets, predictions and runs; a model file
// of every kind; cameras.yml), the repository's own CSVs, the protocol
// lines of hw/PROTOCOL.md and every request and reply it lists, and Tracker
// tables of each delimiter. The seeds are deterministic.
//
//   softik_fuzz_seeds SOURCE_DIR OUT
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/file_util.h"
#include "hw/cameras.h"
#include "hw/protocol.h"
#include "models/analytical_model.h"
#include "models/bp_model.h"
#include "models/bp_network.h"
#include "models/ensemble_model.h"
#include "models/hysteresis_model.h"
#include "models/inversion_model.h"
#include "models/model_file.h"

namespace fs = std::filesystem;
using namespace softik;

namespace {

fs::path out_dir;
fs::path source_dir;

void Seed(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = out_dir / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The first `lines` lines of a repository file.
std::string Head(const fs::path& path, int lines) {
  std::ifstream in(path, std::ios::binary);
  std::string out, line;
  for (int i = 0; i < lines && std::getline(in, line); ++i) out += line + "\n";
  return out;
}

BpNetwork Network(int hidden, double scale) {
  std::vector<Vec3> tips, pressures;
  for (int i = 0; i < 5; ++i) {
    tips.emplace_back(-20.0 + 10 * i, 5.0 * i - 10, 190.0 + 4 * i);
    pressures.emplace_back(20.0 * i, 100.0 - 15 * i, 30.0 + 7 * i);
  }
  BpNetwork net(hidden, Standardisation::Of(tips), Standardisation::Of(pressures));
  std::vector<double> params(static_cast<std::size_t>(net.num_parameters()));
  for (std::size_t i = 0; i < params.size(); ++i) {
    params[i] = scale * (static_cast<double>((i * 37) % 19) / 9.5 - 1.0);
  }
  net.set_parameters(params);
  net.set_input_range(InputRange::Of(tips));
  return net;
}

void CsvSeeds() {
  SampleFile samples;
  samples.comments = {"source: sim rig, seed 1", "grid: 3 x 3 x 3"};
  for (int i = 0; i < 12; ++i) {
    SampleRow r;
    r.pressures_kpa = Vec3(10.0 * (i % 3), 50.0 * (i % 4), 0.5 * i);
    r.tip_mm = Vec3(-12.25 + i, 3.0 - 0.1 * i, 209.5 - i);
    r.rep = i % 2;
    r.measured_kpa = r.pressures_kpa + Vec3(0.01, -0.02, 0.0);
    r.t_s = 0.25 * i;
    samples.rows.push_back(r);
  }
  Seed("csv", "samples_full.csv", FormatSamples(samples));
  SampleFile minimal;
  for (int i = 0; i < 3; ++i) {
    SampleRow r;
    r.pressures_kpa = Vec3(40.0 * i, 0, 120.5);
    r.tip_mm = Vec3(i, -i, 210);
    minimal.rows.push_back(r);
  }
  Seed("csv", "samples_minimal.csv", FormatSamples(minimal));
  Seed("csv", "samples_crlf_bom.csv", "\xEF\xBB\xBF# crlf\r\np1_kpa, p2_kpa ,p3_kpa,x_mm,y_mm,z_mm\r\n\r\n1,2,3,4,5,6\r\n");
  const fs::path tmp = out_dir / "tmp";
  fs::create_directories(tmp);
  std::vector<Target> targets{{Vec3(0, 0, 210), std::nullopt}, {Vec3(-15, 20, 200), std::nullopt}};
  WriteTargets((tmp / "t.csv").string(), targets, {"targets"});
  Seed("csv", "targets.csv", Slurp(tmp / "t.csv"));
  targets[0].t_s = 0.0;
  targets[1].t_s = 0.5;
  WriteTargets((tmp / "t.csv").string(), targets);
  Seed("csv", "targets_timed.csv", Slurp(tmp / "t.csv"));
  std::vector<PredictionRow> predictions(2);
  predictions[0].target = targets[0];
  predictions[0].prediction.pressures_kpa = Vec3(10, 20, 30);
  predictions[1].target = targets[1];
  predictions[1].prediction.status = PredictionStatus::kClamped;
  WritePredictions((tmp / "p.csv").string(), predictions, {"model: bp"});
  Seed("csv", "predictions.csv", Slurp(tmp / "p.csv"));
  std::vector<RunRow> run(2);
  run[1].target_mm = Vec3(1, 2, 3);
  run[1].error_mm = 0.5;
  Seed("csv", "run.csv", FormatRun(run, {"drive"}));
  Seed("csv", "bench_samples_head.csv", Head(source_dir / "bench/results/samples.csv", 40));
  Seed("csv", "golden_table1.csv", Slurp(source_dir / "tests/studies/golden/sample.table1.csv"));
  fs::remove_all(tmp);
}

void ModelSeeds() {
  const PressureLimits limits{0.0, 200.0};
  Provenance prov;
  prov.data_path = "samples.csv";
  prov.data_sha256 = Sha256Hex("samples");
  prov.options_json = R"({"hidden":3,"seed":7})";
  prov.seed = 7;
  prov.softik_version = "0.1.0";
  prov.git_revision = "0000000";
  Seed("model_file", "bp.json", FormatModel(BpInverseModel(Network(3, 0.5), limits), prov));
  AnalyticalParameters ap;
  Seed("model_file", "analytical.json", FormatModel(AnalyticalInverseModel(ap, limits), prov));
  AnalyticalParameters turned = ap;
  turned.rotation_deg = 30.0;
  turned.cap_mm = 5.0;
  turned.chamber_area_mm2 = 30.0;
  turned.projected_area_mm2 = 300.0;
  Seed("model_file", "analytical_turned.json",
       FormatModel(AnalyticalInverseModel(turned, PressureLimits{10.0, 150.0}), prov));
  InversionOptions io;
  Seed("model_file", "inversion_analytical.json",
       FormatModel(InversionModel(std::make_unique<AnalyticalForwardModel>(ap), io, limits), prov));
  io.algorithm = InversionOptions::Algorithm::kLbfgs;
  io.starts = 2;
  io.max_evaluations = 20;
  Seed("model_file", "inversion_bp.json",
       FormatModel(InversionModel(std::make_unique<BpForwardModel>(Network(2, 0.3)), io, limits), prov));
  Seed("model_file", "ensemble.json",
       FormatModel(EnsembleModel({Network(2, 0.5), Network(2, -0.4), Network(3, 0.2)}, 5.0, limits), prov));
  Seed("model_file", "hysteresis.json",
       FormatModel(HysteresisModel(Network(3, 0.5), Vec3(1.5, -0.5, 2.0), 4.0, limits), prov));
}

// The example lines of PROTOCOL.md ("host   -> 1 HELLO*7DF0").
std::vector<std::string> ProtocolMdLines(bool host_only) {
  std::vector<std::string> out;
  std::ifstream in(source_dir / "hw/PROTOCOL.md");
  std::string line;
  while (std::getline(in, line)) {
    for (const char* arrow : {"-> ", "<- "}) {
      const auto at = line.find(arrow);
      if (at == std::string::npos || line.find('*') == std::string::npos) continue;
      if (host_only && std::string(arrow) == "<- ") continue;
      out.push_back(line.substr(at + 3));
    }
  }
  return out;
}

void ProtocolSeeds() {
  std::vector<std::string> bodies = {
      "1 HELLO", "2 LIMITS", "3 SET 40.000 0.000 120.500", "4 READ", "5 VENT", "6 PING", "7 TIP",
      "1 OK HELLO 1 softik-valves 1.0.0 set,read,vent,ping,limits", "2 OK LIMITS 0.000 200.000",
      "3 OK SET 40.000 0.000 120.500", "4 OK READ 39.990 0.010 -0.500", "5 OK VENT",
      "6 OK PING active", "7 OK TIP -12.500 3.250 209.000", "0 ERR 1 CRC", "0 ERR 2 SYNTAX",
      "8 ERR 3 UNKNOWN", "9 ERR 4 LIMIT", "10 ERR 5 ARGUMENT", "11 ERR 6 UNSUPPORTED",
      "12 ERR 7 FAULT", "0 EVT WATCHDOG", "0 EVT OVERPRESSURE 2", "65535 PING"};
  int n = 0;
  for (const std::string& line : ProtocolMdLines(false)) {
    Seed("protocol", "md_" + std::to_string(n++), std::string(1, '\0') + line + "\n");
  }
  n = 0;
  for (const std::string& body : bodies) {
    protocol::Message m;
    std::string why;
    protocol::DecodeMessage(body + "*" + [&] {
      char crc[5];
      std::snprintf(crc, sizeof crc, "%04X", static_cast<unsigned>(protocol::Crc16(body)));
      return std::string(crc);
    }(), &m, &why);
    Seed("protocol", "line_" + std::to_string(n), std::string(1, '\0') + protocol::EncodeMessage(m));
    Seed("protocol", "body_" + std::to_string(n), std::string(1, '\1') + body);
    ++n;
  }
  const double sets[][5] = {{40, 0, 120.5, 0, 200}, {200, 0, 0.0005, 0, 200}, {-5, 0, 5, -10, 10}};
  n = 0;
  for (const auto& v : sets) {
    Seed("protocol", "setpoint_" + std::to_string(n++),
         std::string(1, '\2') + std::string(reinterpret_cast<const char*>(v), sizeof v));
  }
}

void FirmwareSeeds() {
  const std::string calm = "\x80\x80\x80";
  const std::string hot = "\x80\xC0\x80";  // chamber 2 reads 128 kPa above its valve
  std::string session;
  for (const char* body : {"1 HELLO", "2 LIMITS", "3 SET 40.000 0.000 120.500", "4 READ",
                           "5 PING", "6 SET 250 0 0", "7 SET 1 2", "8 TIP", "9 FOO", "10 VENT"}) {
    session += std::string(body) + "\n";
  }
  Seed("firmware_line", "session_crc", "\x01" + calm + session);
  Seed("firmware_line", "session_trip", "\x01" + hot + "1 SET 100 100 100\n2 PING\n3 VENT\n4 PING\n");
  Seed("firmware_line", "session_raised_limits", "\x03" + calm + session);
  std::string md;
  for (const std::string& line : ProtocolMdLines(true)) md += line + "\n";
  Seed("firmware_line", "protocol_md", std::string(1, '\0') + calm + md + "1 HELLO*0000\nnoise\r\n\n");
  Seed("firmware_line", "long_line", "\x01" + calm + std::string(120, '9') + "\n1 PING\n");
}

void TrackerSeeds() {
  Seed("tracker", "tab.txt", std::string(1, '\0') + "mass A\nt\tx\ty\n0\t1.5\t210\n0,1\t2,5\t209,5\n0.2\t\t\n");
  Seed("tracker", "comma.txt", std::string(1, '\0') + "tip\nT,X,Y,v_{x}\n0,1,2,9\n0.1,,,\n0.2,3,4,9\n");
  Seed("tracker", "semicolon.txt", std::string(1, '\0') + "\xEF\xBB\xBFtip\r\nt;x;y\r\n0;1,0;2,0\r\n0,5;3;4\r\n");
  Seed("tracker", "spaces.txt", std::string(1, '\0') + "tip\n  t    x    y\n  0   -1.0  200\n  0.1  -2.0  201\n");
  Seed("tracker", "by_row.txt", std::string(1, '\1') + "A\nx,y\n1,2\n3,4\n");
  Seed("tracker", "schedule.txt",
       std::string(1, '\2') + "front\nt\tx\ty\n0\t0.01\t0.2\n1\t0.02\t0.21\n\n%%\n"
       "# schedule\np1_kpa,p2_kpa,p3_kpa,t_s,rep\n0,0,0,0,0\n40,0,0,1.01,1\n");
  Seed("tracker", "schedule_by_row.txt",
       std::string(1, '\1') + "x,z\nx,y\n1,2\n3,4\n\n%%\np1_kpa,p2_kpa,p3_kpa\n0,0,0\n10,20,30\n");
}

void CameraSeeds() {
  CameraSetup setup;
  for (int i = 0; i < 2; ++i) {
    CameraModel& c = setup.cameras[static_cast<std::size_t>(i)];
    c.source = i == 0 ? "0" : "frames/b_%04d.png";
    c.width_px = 640;
    c.height_px = 480;
    c.camera_matrix << 800, 0, 320, 0, 800, 240, 0, 0, 1;
    // Camera a looks along +y, camera b along -x, both at the tip from 400 mm.
    if (i == 0) {
      c.rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      c.distortion = {-0.1, 0.01, 0.0, 0.0};
    } else {
      c.rotation << 0, 1, 0, 0, 0, -1, -1, 0, 0;
      c.distortion = {-0.05, 0.002, 0.001, -0.001, 0.0005};
    }
    c.translation_mm = -c.rotation * Vec3(i == 0 ? 0 : 400, i == 0 ? -400 : 0, 200);
  }
  setup.length_at_rest_mm = 210.0;
  const fs::path tmp = out_dir / "tmp";
  fs::create_directories(tmp);
  WriteCameras((tmp / "cameras.yml").string(), setup);
  Seed("cameras", "cameras.yml", Slurp(tmp / "cameras.yml"));
  setup.marker.hue_min = 170;
  setup.marker.hue_max = 10;
  setup.cameras[1].distortion.clear();
  setup.frames_per_measurement = 1;
  WriteCameras((tmp / "cameras.yml").string(), setup);
  Seed("cameras", "cameras_red_marker.yml", Slurp(tmp / "cameras.yml"));
  fs::remove_all(tmp);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: softik_fuzz_seeds SOURCE_DIR OUT\n";
    return 2;
  }
  source_dir = argv[1];
  out_dir = argv[2];
  try {
    CsvSeeds();
    ModelSeeds();
    ProtocolSeeds();
    FirmwareSeeds();
    TrackerSeeds();
    CameraSeeds();
  } catch (const std::exception& e) {
    std::cerr << "softik_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
