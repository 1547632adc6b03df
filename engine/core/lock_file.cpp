#include "engine/core/lock_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>

#include "engine/core/error.hpp"

namespace demlab {

long lock_holder(const std::string& path) {
  std::ifstream in(path);
  long pid = 0;
  return in >> pid ? pid : 0;
}

bool process_alive(long pid) {
  if (pid <= 0 || (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM)) return false;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;  // no /proc: trust kill()
  const std::size_t close = line.rfind(')');  // the state follows "pid (comm)"
  const char state = close != std::string::npos && close + 2 < line.size() ? line[close + 2] : 'R';
  return state != 'Z' && state != 'X';
}

long take_lock(const std::string& path) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd >= 0) {
      const std::string pid = std::to_string(getpid()) + "\n";
      [[maybe_unused]] const ssize_t n = write(fd, pid.data(), pid.size());
      close(fd);
      return 0;
    }
    if (errno != EEXIST) simulation_error("cannot create the lock file '", path, "': ", std::strerror(errno));
    const long holder = lock_holder(path);
    if (process_alive(holder) && holder != getpid()) return holder;
    ::unlink(path.c_str());  // stale: its process is gone
  }
  simulation_error("cannot take the lock file '", path, "'");
}

}  // namespace demlab
