// safewalk::client — Node, Writer<T>, Reader<T> on the Fast DDS 2.9 DCPS API.
#include "safewalk/client/node.hpp"

#include "safewalkPubSubTypes.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/utils/md5.h>

#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

namespace safewalk::client {

namespace {

template <class T>
struct PubSubOf;
template <>
struct PubSubOf<safewalk::RobotState> {
  using type = safewalk::RobotStatePubSubType;
};
template <>
struct PubSubOf<safewalk::CrowdObservation> {
  using type = safewalk::CrowdObservationPubSubType;
};
template <>
struct PubSubOf<safewalk::WalkGoal> {
  using type = safewalk::WalkGoalPubSubType;
};
template <>
struct PubSubOf<safewalk::WalkPlan> {
  using type = safewalk::WalkPlanPubSubType;
};
template <>
struct PubSubOf<safewalk::ServerDiagnostics> {
  using type = safewalk::ServerDiagnosticsPubSubType;
};

// The generated type support with two defects of fastddsgen 2.3.0 removed,
// so that no message can abort the process:
// - getKey() serializes the key into a fixed 260-byte buffer (an unbounded
//   string is sized as 255 characters) and lets NotEnoughMemoryException
//   escape for a longer robot_id, out of DataWriter::write() or out of a
//   Fast DDS receive thread (std::terminate). Here the buffer fits the key;
//   the hash is the same MD5 of the big-endian CDR key (RTPS 9.6.3.8), so
//   short keys hash exactly as the generated code and other vendors do.
// - deserialize() only catches NotEnoughMemoryException; a malformed
//   sample can also throw BadParamException or std::bad_alloc. Here any
//   exception rejects the sample.
template <class T>
class SafeTypeSupport : public PubSubOf<T>::type {
  using Base = typename PubSubOf<T>::type;

 public:
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    try {
      return Base::deserialize(payload, data);
    } catch (const std::exception&) {
      return false;
    }
  }

  bool getKey(void* data, InstanceHandle_t* handle, bool /*force_md5*/) override {
    const T& sample = *static_cast<const T*>(data);
    // Key = robot_id: 4-byte length + characters + NUL (+ alignment slack).
    const std::size_t size = 4 + sample.robot_id().size() + 1 + 8;
    std::vector<char> buffer(size, 0);
    try {
      eprosima::fastcdr::FastBuffer fast_buffer(buffer.data(), buffer.size());
      eprosima::fastcdr::Cdr ser(fast_buffer, eprosima::fastcdr::Cdr::BIG_ENDIANNESS);
      sample.serializeKey(ser);
      MD5 md5;  // fastrtps/utils/md5.h (global namespace)
      md5.init();
      md5.update(reinterpret_cast<const unsigned char*>(buffer.data()),
                 static_cast<unsigned int>(ser.getSerializedDataLength()));
      md5.finalize();
      for (int i = 0; i < 16; ++i) handle->value[i] = md5.digest[i];
      return true;
    } catch (const std::exception&) {
      return false;
    }
  }
};

fdds::DomainParticipantFactory* factory() { return fdds::DomainParticipantFactory::get_instance(); }

bool readable(const std::string& path) {
  std::ifstream in(path);
  return in.good();
}

eprosima::fastrtps::Duration_t to_dds(Duration d) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  if (ns <= 0) return eprosima::fastrtps::Duration_t(0, 0);
  return eprosima::fastrtps::Duration_t(static_cast<int32_t>(ns / 1000000000),
                                        static_cast<uint32_t>(ns % 1000000000));
}

// Matched-count bookkeeping shared by writer and reader listeners.
struct MatchCounter {
  mutable std::mutex mutex;
  mutable std::condition_variable changed;
  int count = 0;
  void set(int n) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      count = n;
    }
    changed.notify_all();
  }
  bool wait(Duration timeout, int n) const {
    std::unique_lock<std::mutex> lock(mutex);
    return changed.wait_for(lock, timeout, [&] { return count >= n; });
  }
  int get() const {
    std::lock_guard<std::mutex> lock(mutex);
    return count;
  }
};

}  // namespace

// ---- resolve_qos_file --------------------------------------------------------

const char* default_qos_file() { return paths::qos_file(); }

std::string resolve_qos_file(const std::string& explicit_path) {
  std::string path;
  std::string rule;
  if (!explicit_path.empty()) {
    path = explicit_path;
    rule = "given explicitly";
  } else if (const char* env = std::getenv("SAFEWALK_QOS_FILE"); env != nullptr && *env != '\0') {
    path = env;
    rule = "from $SAFEWALK_QOS_FILE";
  } else {
    path = default_qos_file();
    rule = "the data directory's, " + paths::describe(paths::data_dir().rule);
  }
  if (!readable(path)) {
    throw DdsError("QoS profile file '" + path + "' (" + rule + ") is not readable");
  }
  return path;
}

// ---- DDS Security ------------------------------------------------------------

namespace {

constexpr const char* kPartitionPrefix = "safewalk.";  // scripts/security-setup PARTITION_PREFIX
constexpr const char* kAnyRobot = "*";                 // partition wildcard: every robot
constexpr const char* kAuth = "dds.sec.auth.builtin.PKI-DH.";
constexpr const char* kAccess = "dds.sec.access.builtin.Access-Permissions.";

}  // namespace

std::string robot_partition(const std::string& robot_id) {
  return kPartitionPrefix + (robot_id.empty() ? std::string(kAnyRobot) : robot_id);
}

std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir) {
  std::map<std::string, std::string> uri;
  for (const char* name : kSecurityFiles) {
    const std::filesystem::path path = std::filesystem::absolute(std::filesystem::path(dir) / name);
    if (!readable(path.string())) {
      throw DdsError("DDS Security file '" + path.string() + "' is missing or not readable (make the role "
                     "folders with scripts/security-setup)");
    }
    uri[name] = "file://" + path.string();
  }
  const std::string auth = kAuth;
  const std::string access = kAccess;
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", uri["identity_ca.pem"]},
      {auth + "identity_certificate", uri["cert.pem"]},
      {auth + "private_key", uri["key.pem"]},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", uri["permissions_ca.pem"]},
      {access + "governance", uri["governance.p7s"]},
      {access + "permissions", uri["permissions.p7s"]},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

// ---- Node --------------------------------------------------------------------

struct Node::Impl {
  int domain_id = 0;
  std::string qos_file;
  std::string security_dir;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::mutex mutex;  // topics
  std::map<std::string, fdds::Topic*> topics;

  ~Impl() {
    if (participant != nullptr) {
      participant->delete_contained_entities();
      factory()->delete_participant(participant);
    }
  }

  template <class T>
  fdds::Topic* topic() {
    const char* name = TopicTraits<T>::topic;
    std::lock_guard<std::mutex> lock(mutex);
    auto it = topics.find(name);
    if (it != topics.end()) return it->second;
    fdds::TypeSupport type(new SafeTypeSupport<T>());
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw DdsError(std::string("cannot register type ") + type.get_type_name() + " for topic " + name);
    }
    fdds::Topic* t = participant->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw DdsError(std::string("cannot create topic ") + name);
    topics.emplace(name, t);
    return t;
  }
};

Node::Node(int domain_id, const std::string& qos_file) : Node(domain_id, NodeOptions{qos_file, "", ""}) {}

Node::Node(int domain_id, const NodeOptions& options) : impl_(std::make_shared<Impl>()) {
  if (domain_id < 0 || domain_id > 232) {
    throw DdsError("domain id " + std::to_string(domain_id) + " is outside 0..232");
  }
  impl_->domain_id = domain_id;
  impl_->qos_file = resolve_qos_file(options.qos_file);
  impl_->security_dir = options.security_dir;
  std::vector<std::pair<std::string, std::string>> properties;
  if (!options.security_dir.empty()) properties = security_properties(options.security_dir);
  // Profiles are loaded lazily by Fast DDS: load the defaults first, then ours
  // (loading the same file twice is a no-op).
  factory()->load_profiles();
  if (factory()->load_XML_profiles_file(impl_->qos_file) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot load QoS profiles from '" + impl_->qos_file + "'");
  }
  const std::string where = "a participant on domain " + std::to_string(domain_id) + " with profile " +
                            kParticipantProfile + " of '" + impl_->qos_file + "'";
  if (properties.empty()) {
    impl_->participant = factory()->create_participant_with_profile(domain_id, kParticipantProfile);
  } else {
    fdds::DomainParticipantQos qos;
    if (factory()->get_participant_qos_from_profile(kParticipantProfile, qos) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot read " + where);
    }
    for (const auto& [name, value] : properties) qos.properties().properties().emplace_back(name, value);
    impl_->participant = factory()->create_participant(domain_id, qos);
  }
  if (impl_->participant == nullptr) {
    throw DdsError("cannot create " + where +
                   (properties.empty() ? std::string()
                                       : " and the DDS Security files of '" + options.security_dir +
                                             "' (are they of one CA, signed, and valid now?)"));
  }
  fdds::PublisherQos publisher_qos = impl_->participant->get_default_publisher_qos();
  fdds::SubscriberQos subscriber_qos = impl_->participant->get_default_subscriber_qos();
  if (!properties.empty()) {
    const std::string partition = robot_partition(options.robot_id);
    publisher_qos.partition().push_back(partition.c_str());
    subscriber_qos.partition().push_back(partition.c_str());
  }
  impl_->publisher = impl_->participant->create_publisher(publisher_qos);
  impl_->subscriber = impl_->participant->create_subscriber(subscriber_qos);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr) {
    throw DdsError("cannot create the publisher/subscriber on domain " + std::to_string(domain_id));
  }
}

Node::~Node() = default;
Node::Node(Node&&) noexcept = default;
Node& Node::operator=(Node&&) noexcept = default;

int Node::domain_id() const { return impl_->domain_id; }
const std::string& Node::qos_file() const { return impl_->qos_file; }
const std::string& Node::security_dir() const { return impl_->security_dir; }
fdds::DomainParticipant* Node::participant() const { return impl_->participant; }
fdds::Subscriber* Node::subscriber() const { return impl_->subscriber; }

template <class T>
fdds::Topic* Node::topic() {
  return impl_->template topic<T>();
}

// ---- Writer<T> ---------------------------------------------------------------

template <class T>
struct Writer<T>::Impl : fdds::DataWriterListener {
  std::shared_ptr<Node::Impl> node;
  fdds::DataWriter* writer = nullptr;
  MatchCounter matched;

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& info) override {
    matched.set(info.current_count);
  }

  ~Impl() override {
    if (writer != nullptr) {
      writer->set_listener(nullptr);
      node->publisher->delete_datawriter(writer);
    }
  }
};

template <class T>
Writer<T>::Writer(Node& node, const std::string& profile) : impl_(std::make_unique<Impl>()) {
  impl_->node = node.impl_;
  fdds::Topic* topic = impl_->node->template topic<T>();
  impl_->writer = impl_->node->publisher->create_datawriter_with_profile(topic, profile, impl_.get());
  if (impl_->writer == nullptr) {
    throw DdsError(std::string("cannot create a writer on ") + TopicTraits<T>::topic + " with profile " +
                   profile + " of '" + impl_->node->qos_file + "'");
  }
}

template <class T>
Writer<T>::~Writer() = default;
template <class T>
Writer<T>::Writer(Writer&&) noexcept = default;
template <class T>
Writer<T>& Writer<T>::operator=(Writer&&) noexcept = default;

template <class T>
void Writer<T>::write(const T& sample) {
  if (!impl_->writer->write(const_cast<T*>(&sample))) {
    throw DdsError(std::string("write on ") + TopicTraits<T>::topic + " failed");
  }
}

template <class T>
bool Writer<T>::wait_for_match(Duration timeout, int count) const {
  return impl_->matched.wait(timeout, count);
}

template <class T>
int Writer<T>::matched() const {
  return impl_->matched.get();
}

template <class T>
bool Writer<T>::wait_for_acknowledgments(Duration timeout) const {
  return impl_->writer->wait_for_acknowledgments(to_dds(timeout)) == ReturnCode_t::RETCODE_OK;
}

template <class T>
void Writer<T>::write_when_matched(const T& sample, Duration timeout, int readers) {
  const auto in_seconds = [](Duration d) {
    std::ostringstream s;
    s << std::chrono::duration<double>(d).count() << " s";
    return s.str();
  };
  if (!wait_for_match(timeout, readers)) {
    throw DdsError(std::string("no reader of ") + TopicTraits<T>::topic + " matched on domain " +
                   std::to_string(impl_->node->domain_id) + " within " + in_seconds(timeout) +
                   (readers > 1 ? " (" + std::to_string(matched()) + " of " + std::to_string(readers) + ")" : "") +
                   ": is safewalk-server running on that domain?");
  }
  write(sample);
  if (!wait_for_acknowledgments(timeout)) {
    throw DdsError(std::string("the sample written on ") + TopicTraits<T>::topic + " was not acknowledged within " +
                   in_seconds(timeout));
  }
}

// ---- Reader<T> ---------------------------------------------------------------

template <class T>
struct Reader<T>::Impl : fdds::DataReaderListener {
  std::shared_ptr<Node::Impl> node;
  fdds::DataReader* reader = nullptr;
  MatchCounter matched;
  Callback callback;
  std::mutex callback_mutex;  // held while the callback runs; cleared on destruction
  mutable std::mutex queue_mutex;
  std::condition_variable queue_changed;
  std::deque<T> queue;

  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& info) override {
    matched.set(info.current_count);
  }

  void on_data_available(fdds::DataReader* r) override {
    T sample;
    fdds::SampleInfo info;
    while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::unique_lock<std::mutex> lock(callback_mutex);
      if (callback) {
        callback(std::move(sample));
      } else {
        lock.unlock();
        {
          std::lock_guard<std::mutex> qlock(queue_mutex);
          queue.push_back(std::move(sample));
        }
        queue_changed.notify_all();
      }
      sample = T();
    }
  }

  ~Impl() override {
    {
      std::lock_guard<std::mutex> lock(callback_mutex);
      callback = nullptr;
    }
    if (reader != nullptr) {
      reader->set_listener(nullptr);
      node->subscriber->delete_datareader(reader);
    }
  }
};

template <class T>
Reader<T>::Reader(Node& node, Callback callback, const std::string& profile)
    : impl_(std::make_unique<Impl>()) {
  impl_->node = node.impl_;
  impl_->callback = std::move(callback);
  fdds::Topic* topic = impl_->node->template topic<T>();
  impl_->reader = impl_->node->subscriber->create_datareader_with_profile(topic, profile, impl_.get());
  if (impl_->reader == nullptr) {
    throw DdsError(std::string("cannot create a reader on ") + TopicTraits<T>::topic + " with profile " +
                   profile + " of '" + impl_->node->qos_file + "'");
  }
}

template <class T>
Reader<T>::~Reader() = default;
template <class T>
Reader<T>::Reader(Reader&&) noexcept = default;
template <class T>
Reader<T>& Reader<T>::operator=(Reader&&) noexcept = default;

template <class T>
std::optional<T> Reader<T>::take() {
  std::lock_guard<std::mutex> lock(impl_->queue_mutex);
  if (impl_->queue.empty()) return std::nullopt;
  std::optional<T> sample(std::move(impl_->queue.front()));
  impl_->queue.pop_front();
  return sample;
}

template <class T>
std::optional<T> Reader<T>::wait_for_sample(Duration timeout) {
  std::unique_lock<std::mutex> lock(impl_->queue_mutex);
  if (!impl_->queue_changed.wait_for(lock, timeout, [&] { return !impl_->queue.empty(); })) {
    return std::nullopt;
  }
  std::optional<T> sample(std::move(impl_->queue.front()));
  impl_->queue.pop_front();
  return sample;
}

template <class T>
std::size_t Reader<T>::queued() const {
  std::lock_guard<std::mutex> lock(impl_->queue_mutex);
  return impl_->queue.size();
}

template <class T>
bool Reader<T>::wait_for_match(Duration timeout, int count) const {
  return impl_->matched.wait(timeout, count);
}

template <class T>
int Reader<T>::matched() const {
  return impl_->matched.get();
}

// The five topic types.
template class Writer<safewalk::RobotState>;
template class Writer<safewalk::CrowdObservation>;
template class Writer<safewalk::WalkGoal>;
template class Writer<safewalk::WalkPlan>;
template class Writer<safewalk::ServerDiagnostics>;
template class Reader<safewalk::RobotState>;
template class Reader<safewalk::CrowdObservation>;
template class Reader<safewalk::WalkGoal>;
template class Reader<safewalk::WalkPlan>;
template class Reader<safewalk::ServerDiagnostics>;
template fdds::Topic* Node::topic<safewalk::RobotState>();
template fdds::Topic* Node::topic<safewalk::CrowdObservation>();
template fdds::Topic* Node::topic<safewalk::WalkGoal>();
template fdds::Topic* Node::topic<safewalk::WalkPlan>();
template fdds::Topic* Node::topic<safewalk::ServerDiagnostics>();

}  // namespace safewalk::client
