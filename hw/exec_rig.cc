#include "hw/exec_rig.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "core/error.h"

namespace softik {
namespace {

// Waits up to `timeout_ms` for `pid`; true (and *status) once it exited.
bool WaitFor(pid_t pid, int timeout_ms, int* status) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    const pid_t r = ::waitpid(pid, status, WNOHANG);
    if (r == pid) return true;
    if (r < 0 && errno != EINTR) return true;  // not ours any more
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::string DescribeStatus(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

}  // namespace

ExecOptions::ExecOptions() {
  protocol.reply_timeout_ms = 10000;
  protocol.retries = 1;
  protocol.connect_timeout_ms = 20000;
  protocol.heartbeat_ms = 0;
  // A simulator answers SET once it has settled; nothing to poll.
  protocol.settle_timeout_ms = 0;
}

bool ExecOptions::IsValid(std::string* error) const {
  if (exit_timeout_ms < 0) {
    if (error) *error = "exit timeout must be >= 0 ms";
    return false;
  }
  return protocol.IsValid(error);
}

ExecRig::ExecRig(const std::string& command, const ExecOptions& options)
    : ProtocolRig(options.protocol, "exec '" + command + "'"), options_(options) {
  std::string why;
  if (command.empty()) throw InputError("--rig exec:COMMAND: the command is empty");
  if (!options.IsValid(&why)) throw InputError(what() + ": " + why);
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0) throw RuntimeError(what() + ": pipe: " + std::strerror(errno));
  if (::pipe2(out, O_CLOEXEC) != 0) {
    const int err = errno;
    ::close(in[0]);
    ::close(in[1]);
    throw RuntimeError(what() + ": pipe: " + std::strerror(err));
  }
  // Everything the child needs is prepared before fork: after it, only
  // async-signal-safe calls.
  const char* argv[] = {"sh", "-c", command.c_str(), nullptr};
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string_view entry(*e);
    if (entry.starts_with("SOFTIK_SEED=") || entry.starts_with("SOFTIK_RIG_CONFIG=") ||
        entry.starts_with("SOFTIK_RIG_IDEAL=")) {
      continue;  // softik's own settings replace the inherited ones
    }
    env_strings.emplace_back(entry);
  }
  if (options.seed) env_strings.push_back("SOFTIK_SEED=" + std::to_string(*options.seed));
  if (!options.config_path.empty()) env_strings.push_back("SOFTIK_RIG_CONFIG=" + options.config_path);
  if (options.ideal) env_strings.push_back("SOFTIK_RIG_IDEAL=1");
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  // The child's stderr goes to an in-memory file, whose last line a failure
  // message quotes, so that softik's error stays one line;
  // SOFTIK_EXEC_STDERR=inherit passes it through instead.
  const char* stderr_mode = std::getenv("SOFTIK_EXEC_STDERR");
  if (stderr_mode == nullptr || std::string_view(stderr_mode) != "inherit") {
    stderr_fd_ = ::memfd_create("softik-exec-stderr", MFD_CLOEXEC);
  }
  pid_ = ::fork();
  if (pid_ < 0) {
    const int err = errno;
    for (int fd : {in[0], in[1], out[0], out[1]}) ::close(fd);
    if (stderr_fd_ >= 0) ::close(stderr_fd_);
    stderr_fd_ = -1;
    throw RuntimeError(what() + ": fork: " + std::strerror(err));
  }
  if (pid_ == 0) {
    ::setpgid(0, 0);
    ::signal(SIGPIPE, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (::dup2(in[0], 0) < 0 || ::dup2(out[1], 1) < 0) ::_exit(127);
    if (stderr_fd_ >= 0 && ::dup2(stderr_fd_, 2) < 0) ::_exit(127);
    ::execve("/bin/sh", const_cast<char* const*>(argv), envp.data());
    ::_exit(127);
  }
  ::setpgid(pid_, pid_);  // both sides set it, whichever runs first
  ::close(in[0]);
  ::close(out[1]);
  to_child_ = in[1];
  from_child_ = out[0];
  ::fcntl(to_child_, F_SETFL, ::fcntl(to_child_, F_GETFL) | O_NONBLOCK);
  ::fcntl(from_child_, F_SETFL, ::fcntl(from_child_, F_GETFL) | O_NONBLOCK);
  try {
    Connect(std::make_unique<FdLineChannel>(from_child_, to_child_));
  } catch (...) {
    Disconnect();
    Reap();
    if (stderr_fd_ >= 0) ::close(stderr_fd_);
    stderr_fd_ = -1;
    throw;
  }
}

ExecRig::~ExecRig() {
  Disconnect();
  Reap();
  if (stderr_fd_ >= 0) ::close(stderr_fd_);
}

std::string ExecRig::ClosedReason() {
  int status = 0;
  if (pid_ > 0 && exit_status_ < 0 && WaitFor(pid_, 200, &status)) {
    exit_status_ = status;
    pid_ = -1;
  }
  const std::string last = LastStderrLine();
  return "the command closed its stdout" +
         (exit_status_ >= 0 ? " (" + DescribeStatus(exit_status_) + ")" : std::string()) +
         (last.empty() ? std::string() : "; its stderr ends: " + last);
}

std::string ExecRig::LastStderrLine() const {
  if (stderr_fd_ < 0) return "";
  struct stat st {};
  if (::fstat(stderr_fd_, &st) != 0 || st.st_size <= 0) return "";
  const off_t tail = std::min<off_t>(st.st_size, 4096);
  std::string buf(static_cast<std::size_t>(tail), '\0');
  const ssize_t n = ::pread(stderr_fd_, buf.data(), buf.size(), st.st_size - tail);
  if (n <= 0) return "";
  buf.resize(static_cast<std::size_t>(n));
  std::size_t end = buf.find_last_not_of(" \t\r\n");
  if (end == std::string::npos) return "";
  const std::size_t begin = buf.find_last_of("\r\n", end);
  std::string line = buf.substr(begin == std::string::npos ? 0 : begin + 1, end + 1 - (begin == std::string::npos ? 0 : begin + 1));
  for (char& c : line) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  if (line.size() > 200) line = line.substr(0, 197) + "...";
  return line;
}

void ExecRig::Reap() noexcept {
  if (to_child_ >= 0) ::close(to_child_);
  to_child_ = -1;
  if (pid_ > 0) {
    int status = 0;
    if (!WaitFor(pid_, options_.exit_timeout_ms, &status)) {
      ::kill(-pid_, SIGTERM);
      ::kill(pid_, SIGTERM);
      if (!WaitFor(pid_, 1000, &status)) {
        ::kill(-pid_, SIGKILL);
        ::kill(pid_, SIGKILL);
        while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
        }
      }
    }
    exit_status_ = status;
    pid_ = -1;
  }
  if (from_child_ >= 0) ::close(from_child_);
  from_child_ = -1;
}

std::unique_ptr<Rig> StartExecRig(const std::string& command, const RigOptions& options) {
  ExecOptions exec;
  exec.protocol.limits = options.limits;
  exec.seed = options.seed;
  exec.ideal = options.ideal;
  if (!options.config_path.empty()) {
    // Checked here, so a bad path is softik's error rather than the child's.
    std::error_code ec;
    const std::filesystem::path path = std::filesystem::absolute(options.config_path, ec);
    std::ifstream probe(options.config_path);
    if (ec || !probe || std::filesystem::is_directory(options.config_path, ec)) {
      throw InputError(options.config_path + ": cannot read the rig configuration (--rig-config)");
    }
    exec.config_path = path.string();
  }
  return std::make_unique<ExecRig>(command, exec);
}

}  // namespace softik
