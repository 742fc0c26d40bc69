// safewalk::client — typed DDS publishers and subscribers of the safewalk
// topics, with the project's QoS (config/qos.xml).
//
//   safewalk::client::Node node(/*domain_id=*/0);
//   safewalk::client::Writer<safewalk::WalkGoal> goals(node);
//   safewalk::client::Writer<safewalk::RobotState> states(node);
//   safewalk::client::Reader<safewalk::WalkPlan> plans(node);
//   goals.write_when_matched(goal, std::chrono::seconds(5));  // throws when no server hears it
//   states.wait_for_match(std::chrono::seconds(5));
//   states.write(state);
//   std::optional<safewalk::WalkPlan> plan = plans.wait_for_sample(std::chrono::seconds(1));
//
// What to do with a plan (empty plans, the next state's support foot):
// safewalk/client/robot.hpp.
//
// A Node owns one DomainParticipant (with one Publisher and one Subscriber);
// Writers and Readers keep their Node's participant alive, so they may be
// destroyed in any order. Every constructor throws DdsError when a DDS entity
// cannot be created; the message names the entity, the topic and the profile.
#pragma once

#include "safewalk/client/topics.hpp"
#include "safewalk/paths/data_dir.hpp"

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Subscriber;
class Topic;
}

namespace safewalk::client {

/// A DDS entity could not be created, a QoS file not loaded, a write failed.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The QoS profile file to load: `explicit_path` when not empty, else
/// $SAFEWALK_QOS_FILE when set and not empty, else default_qos_file().
/// Throws DdsError when the chosen file is not readable (the message says
/// which rule chose it).
std::string resolve_qos_file(const std::string& explicit_path = "");

/// The data directory's qos.xml (safewalk::paths::data_dir(): installed,
/// <prefix>/share/safewalk/qos.xml; in the build tree, config/qos.xml).
const char* default_qos_file();

using Duration = std::chrono::steady_clock::duration;

/// The files of a DDS Security role folder made by scripts/security-setup
/// (docs/security.md), in the order Node checks them.
inline constexpr const char* kSecurityFiles[] = {"identity_ca.pem", "cert.pem",       "key.pem",
                                                 "permissions_ca.pem", "governance.p7s", "permissions.p7s"};

/// The DDS partition of robot `robot_id`'s data under DDS Security:
/// "safewalk.<robot_id>"; an empty id gives "safewalk.*" (every robot).
std::string robot_partition(const std::string& robot_id);

struct NodeOptions {
  std::string qos_file;      ///< "" = resolve_qos_file() rules
  /// "" = no DDS Security (today's plain participant). Else a role folder of
  /// scripts/security-setup: the participant authenticates with its files
  /// (builtin PKI-DH, Access-Permissions, AES-GCM-GMAC), and the Node's
  /// publisher and subscriber use the partition robot_partition(robot_id).
  std::string security_dir;
  std::string robot_id;      ///< with security_dir: whose partition ("" = every robot)
};

/// The participant properties of DDS Security for role folder `dir`
/// (dds.sec.auth/access/crypto.*, file:// URIs of absolute paths). Throws
/// DdsError naming the first file of kSecurityFiles that is missing or not
/// readable.
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir);

class Node {
 public:
  /// Loads the QoS profiles (resolve_qos_file(qos_file)) and creates a
  /// participant on `domain_id` (0..232) with the safewalk_participant profile.
  explicit Node(int domain_id, const std::string& qos_file = "");
  /// The same with NodeOptions; with a security_dir its files are checked
  /// (security_properties) before any DDS entity is created.
  Node(int domain_id, const NodeOptions& options);
  ~Node();
  Node(Node&&) noexcept;
  Node& operator=(Node&&) noexcept;

  int domain_id() const;
  /// The QoS file actually loaded.
  const std::string& qos_file() const;
  /// The DDS Security role folder ("" = no security).
  const std::string& security_dir() const;
  /// The underlying participant, for plain Fast DDS use.
  eprosima::fastdds::dds::DomainParticipant* participant() const;
  /// The node's subscriber (in the robot's partition under DDS Security),
  /// for plain Fast DDS readers that must match what the node's Readers match.
  eprosima::fastdds::dds::Subscriber* subscriber() const;
  /// The node's topic of T (one of the five topic types), created on first
  /// use with the client's type support (which no sample can abort): what a
  /// plain Fast DDS reader or writer of the node must use.
  template <class T>
  eprosima::fastdds::dds::Topic* topic();

  struct Impl;  // shared with Writer/Reader (keeps the participant alive)

 private:
  std::shared_ptr<Impl> impl_;
  template <class T>
  friend class Writer;
  template <class T>
  friend class Reader;
};

/// Publishes T on TopicTraits<T>::topic with TopicTraits<T>::writer_profile.
/// T is one of safewalk::RobotState, CrowdObservation, WalkGoal, WalkPlan.
template <class T>
class Writer {
 public:
  /// Throws DdsError. `profile` overrides the data_writer profile.
  explicit Writer(Node& node, const std::string& profile = TopicTraits<T>::writer_profile);
  ~Writer();
  Writer(Writer&&) noexcept;
  Writer& operator=(Writer&&) noexcept;

  /// Publishes one sample; throws DdsError when Fast DDS refuses it.
  void write(const T& sample);

  /// Blocks until at least `count` readers are matched; false on timeout.
  bool wait_for_match(Duration timeout, int count = 1) const;
  int matched() const;

  /// Reliable topics: blocks until every matched reader acknowledged every
  /// sample written so far (so that, e.g., the crowd of period k is in the
  /// server's queue before state k is written); false on timeout. With no
  /// reader matched it returns true at once: nobody got the sample.
  bool wait_for_acknowledgments(Duration timeout) const;

  /// Writes `sample` to at least `readers` matched readers and returns once
  /// they all acknowledged it (it is then in the server's queue: a goal
  /// written this way is applied before any state written after it).
  /// Waits up to `timeout` for the match, then up to `timeout` for the
  /// acknowledgment. Throws DdsError, without writing, when fewer than
  /// `readers` readers matched in time ("no reader of safewalk/goal matched
  /// on domain 3 within 5 s: is safewalk-server running on that domain?"),
  /// and when the acknowledgment did not come in time.
  void write_when_matched(const T& sample, Duration timeout, int readers = 1);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Subscribes to T on TopicTraits<T>::topic with TopicTraits<T>::reader_profile.
/// Either a callback receives every valid sample (called on a Fast DDS thread,
/// in arrival order; keep it short), or, without callback, samples are queued
/// (unbounded) and taken with take()/wait_for_sample().
template <class T>
class Reader {
 public:
  using Callback = std::function<void(T&&)>;

  /// Throws DdsError. `profile` overrides the data_reader profile.
  explicit Reader(Node& node, Callback callback = {},
                  const std::string& profile = TopicTraits<T>::reader_profile);
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;

  /// Next queued sample (no callback mode), or nullopt at once.
  std::optional<T> take();
  /// Next queued sample, waiting up to `timeout`; nullopt on timeout.
  std::optional<T> wait_for_sample(Duration timeout);
  /// Samples waiting in the queue.
  std::size_t queued() const;

  /// Blocks until at least `count` writers are matched; false on timeout.
  bool wait_for_match(Duration timeout, int count = 1) const;
  int matched() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace safewalk::client
