// A real `bikestab serve` child process on a free loopback port, for the tests that kill it.
// The constructor starts it with its log (stderr) in a file and waits (bounded) for the
// "listening" line that names the port; the destructor kills a child still running, so a
// failing test leaves no server behind.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace bikestab::test {

class ServeProcess {
 public:
  ServeProcess(const std::string& db, const std::string& log_path) {
    pid_ = fork();
    if (pid_ == 0) {
      // Only async-signal-safe calls between fork and exec.
      const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (log < 0 || ::dup2(log, 2) < 0) _exit(127);
      execl(BIKESTAB_BINARY, BIKESTAB_BINARY, "serve", "--port", "0", "--db", db.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (port_ == 0 && std::chrono::steady_clock::now() < deadline) {
      std::ifstream in(log_path);
      std::stringstream text;
      text << in.rdbuf();
      const std::string log = text.str();
      const std::string marker = "\"url\":\"http://127.0.0.1:";
      if (const auto at = log.find(marker); at != std::string::npos) {
        port_ = std::atoi(log.c_str() + at + marker.size());
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }
  ~ServeProcess() {
    if (running()) signal_and_wait(SIGKILL);
  }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  // The test reaped the child itself (waitpid).
  void mark_reaped() { reaped_ = true; }
  bool running() const { return pid_ > 0 && !reaped_; }

  // Sends `sig` and waits until the child has ended without reaping it: it stays a zombie, as
  // it does while a parent has not called wait yet. The signal that ended it; reaped later
  // by signal_and_wait or the destructor.
  int signal_and_leave_zombie(int sig) {
    siginfo_t info{};
    ::kill(pid_, sig);
    ::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOWAIT);
    return info.si_status;
  }

  // Sends `sig` and reaps the child; its wait status.
  int signal_and_wait(int sig) {
    int status = 0;
    ::kill(pid_, sig);
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return status;
  }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  bool reaped_ = false;
};

}  // namespace bikestab::test
