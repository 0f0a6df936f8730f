#include "studies/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string_view>

#include "core/error.h"
#include "core/file_util.h"

extern char** environ;

namespace softik {
namespace {

// A scratch directory removed on destruction.
class ScratchDir {
 public:
  ScratchDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") +
                          "/softik-plot-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw RuntimeError("cannot create a scratch directory for gnuplot under " + pattern);
    }
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

bool PlainName(const std::string& name) {
  return !name.empty() && name.find('/') == std::string::npos && name != "." && name != ".." &&
         name != "plot.gp" && name != "out.svg" && name != "stderr.txt" && name != "stdout.txt";
}

// Runs `argv` in `dir` with stdin from /dev/null and stdout/stderr to files
// there; returns the exit status (127: could not start).
int RunIn(const std::string& dir, const std::vector<std::string>& args) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "stdout.txt",
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "stderr.txt",
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return 127;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 127;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

std::string FirstErrorLine(const std::string& text) {
  std::string_view v = text;
  // gnuplot's message is usually on the last non-blank line ("line 3: ...").
  while (!v.empty() && (v.back() == '\n' || v.back() == ' ')) v.remove_suffix(1);
  const std::size_t nl = v.rfind('\n');
  std::string line(nl == std::string_view::npos ? v : v.substr(nl + 1));
  if (line.size() > 300) line.resize(300);
  return line.empty() ? "no message" : line;
}

}  // namespace

bool PlotterOptions::IsValid(std::string* error) const {
  if (gnuplot.empty()) {
    *error = "the gnuplot executable name is empty";
    return false;
  }
  if (font.find('"') != std::string::npos || font.find('\n') != std::string::npos) {
    *error = "the plot font must not contain quotes or line breaks";
    return false;
  }
  return true;
}

Plotter::Plotter(PlotterOptions options) : options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw InputError(why);
}

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out + "'";
}

std::string Plotter::Render(const PlotSpec& spec) const {
  if (spec.width_px < 100 || spec.height_px < 100 || spec.width_px > 10000 ||
      spec.height_px > 10000) {
    throw RuntimeError("figure " + spec.name + ": size out of range");
  }
  ScratchDir dir;
  for (const PlotData& d : spec.data) {
    if (!PlainName(d.file_name)) {
      throw RuntimeError("figure " + spec.name + ": bad data file name '" + d.file_name + "'");
    }
    WriteFileAtomic(dir.path() + "/" + d.file_name, d.contents);
  }
  const std::string script = "set terminal svg size " + std::to_string(spec.width_px) + "," +
                             std::to_string(spec.height_px) + " font \"" + options_.font +
                             "\" noenhanced background rgb 'white'\n"
                             "set output 'out.svg'\n"
                             "set encoding utf8\n" +
                             spec.script + "\nset output\n";
  WriteFileAtomic(dir.path() + "/plot.gp", script);
  const int rc = RunIn(dir.path(), {options_.gnuplot, "plot.gp"});
  if (rc == 127) {
    throw RuntimeError("figure " + spec.name + ": cannot run '" + options_.gnuplot +
                       "' (install gnuplot-nox: scripts/setup does)");
  }
  const std::string err = ReadFileOrThrow(dir.path() + "/stderr.txt");
  if (rc != 0) {
    throw RuntimeError("figure " + spec.name + ": gnuplot failed (exit " + std::to_string(rc) +
                       "): " + FirstErrorLine(err));
  }
  const std::string out_path = dir.path() + "/out.svg";
  if (!std::filesystem::exists(out_path)) {
    throw RuntimeError("figure " + spec.name + ": gnuplot wrote no output: " + FirstErrorLine(err));
  }
  std::string svg = ReadFileOrThrow(out_path);
  if (svg.find("<svg") == std::string::npos || svg.find("</svg>") == std::string::npos) {
    throw RuntimeError("figure " + spec.name + ": gnuplot's output is not a whole SVG document");
  }
  // gnuplot warns on stderr (e.g. an empty data set) but succeeds; a figure
  // with warnings is wrong, so they count as errors.
  if (err.find("warning") != std::string::npos) {
    throw RuntimeError("figure " + spec.name + ": gnuplot warned: " + FirstErrorLine(err));
  }
  return svg;
}

std::string Plotter::Version() const {
  ScratchDir dir;
  const int rc = RunIn(dir.path(), {options_.gnuplot, "--version"});
  if (rc != 0) throw RuntimeError("cannot run '" + options_.gnuplot + "' --version");
  std::string out = ReadFileOrThrow(dir.path() + "/stdout.txt");
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

}  // namespace softik
