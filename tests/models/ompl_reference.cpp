#include "models/ompl_reference.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <memory>
#include <ompl/base/spaces/DubinsStateSpace.h>

namespace gto::test {
namespace {

// Evaluates pairs[begin, end) in a forked child; returns false if the child died.
bool evalChunk(const std::vector<PosePair>& pairs, double rho, size_t begin, size_t end,
               std::vector<std::optional<double>>& out) {
  int fd[2];
  if (pipe(fd) != 0) return false;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]);
    close(fd[1]);
    return false;
  }
  if (pid == 0) {
    close(fd[0]);
    // OMPL's assertion text would only clutter the log; the parent reports what matters.
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, STDERR_FILENO);
    auto space = std::make_shared<ompl::base::DubinsStateSpace>(rho, false);
    ompl::base::State* sa = space->allocState();
    ompl::base::State* sb = space->allocState();
    for (size_t i = begin; i < end; ++i) {
      auto* a = sa->as<ompl::base::DubinsStateSpace::StateType>();
      auto* b = sb->as<ompl::base::DubinsStateSpace::StateType>();
      a->setXY(pairs[i].a[0], pairs[i].a[1]);
      a->setYaw(pairs[i].a[2]);
      b->setXY(pairs[i].b[0], pairs[i].b[1]);
      b->setYaw(pairs[i].b[2]);
      const double d = space->distance(sa, sb);
      if (write(fd[1], &d, sizeof d) != static_cast<ssize_t>(sizeof d)) _exit(3);
    }
    space->freeState(sa);
    space->freeState(sb);
    close(fd[1]);
    _exit(0);  // skip atexit handlers and gtest teardown in the child
  }
  close(fd[1]);
  std::vector<double> got;
  double d;
  while (read(fd[0], &d, sizeof d) == static_cast<ssize_t>(sizeof d)) got.push_back(d);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && got.size() == end - begin;
  if (ok)
    for (size_t i = begin; i < end; ++i) out[i] = got[i - begin];
  return ok;
}

}  // namespace

std::vector<std::optional<double>> omplDubinsDistances(const std::vector<PosePair>& pairs,
                                                       double rho) {
  std::vector<std::optional<double>> out(pairs.size());
  constexpr size_t kChunk = 256;
  for (size_t begin = 0; begin < pairs.size(); begin += kChunk) {
    const size_t end = std::min(pairs.size(), begin + kChunk);
    if (evalChunk(pairs, rho, begin, end, out)) continue;
    // Some pair in the chunk made OMPL abort: isolate it pair by pair.
    for (size_t i = begin; i < end; ++i) evalChunk(pairs, rho, i, i + 1, out);
  }
  return out;
}

}  // namespace gto::test
