// A DDS domain id that no other process on this machine holds.
//
// Every DDS test (and the server and simulator it starts) runs on a domain of
// its own, so that parallel ctest runs, two checkouts tested at once and
// people on the default domain 0 never hear each other. A domain derived from
// the pid alone is not enough: two processes can draw the same id, and then a
// plan of one test's server answers the other's robot (seen in CI). The id is
// claimed with an exclusive flock(2) on /tmp/safewalk-dds-domain-<id>.lock,
// held until the process exits (the kernel drops it even on a crash). The
// lock's descriptor is inherited by the processes the test starts (no
// O_CLOEXEC): a server left running by a test that died keeps its domain
// claimed, so the next test cannot draw it and hear that server's plans.
//
// Only domains 1..100 are drawn. A domain's RTPS ports are
// 7400 + 250 * id + {0, 1, 10 + 2p, 11 + 2p} (participant p), and from id 102
// they lie in Linux's ephemeral range (32768-60999,
// /proc/sys/net/ipv4/ip_local_port_range): any process's outgoing socket can
// then hold the domain's discovery port, and a server and robot on that
// domain never discover each other (seen as "no planner found" under load).
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <map>
#include <stdexcept>
#include <string>

namespace safewalk::test {

/// The `index`-th private domain of this process (1..100, every port below
/// the ephemeral range). The same index gives the same id for the process's
/// life.
inline int private_domain_id(int index = 0) {
  static std::map<int, int> claimed;
  if (const auto it = claimed.find(index); it != claimed.end()) return it->second;
  constexpr int kFirst = 1, kCount = 100;
  const int start = static_cast<int>((getpid() * 7L + index * 13L) % kCount);
  for (int k = 0; k < kCount; ++k) {
    const int id = kFirst + (start + k) % kCount;
    const std::string path = "/tmp/safewalk-dds-domain-" + std::to_string(id) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {  // kept open: the lock lives as long as we do
      claimed.emplace(index, id);
      return id;
    }
    ::close(fd);
  }
  throw std::runtime_error("private_domain_id: every DDS domain 1..100 is held by another process");
}

}  // namespace safewalk::test
