// A "ROS 2 node" for the tests: a plain Fast DDS participant that knows only
// the ROS 2 message types (safewalk::ros2_msgs, generated from idl/ros2/),
// with the endpoints an rclcpp default publisher / subscription has on
// rmw_fastrtps: topic "rt/<name>", reliable, volatile, keep last 10.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

namespace safewalk::test {

namespace fdds = eprosima::fastdds::dds;

inline constexpr int kRclcppDefaultDepth = 10;  // rmw_qos_profile_default: keep last 10

/// rmw_qos_profile_default on a DataWriterQos or DataReaderQos.
template <class Qos>
Qos rclcpp_default_qos(Qos qos) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = kRclcppDefaultDepth;
  return qos;
}

class RosParticipant {
 public:
  explicit RosParticipant(int domain) {
    participant_ =
        fdds::DomainParticipantFactory::get_instance()->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
    if (participant_ == nullptr) throw std::runtime_error("ROS participant");
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) throw std::runtime_error("ROS publisher/subscriber");
  }
  ~RosParticipant() {
    for (auto& cleanup : cleanups_) cleanup();
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  RosParticipant(const RosParticipant&) = delete;
  RosParticipant& operator=(const RosParticipant&) = delete;

  fdds::Topic* topic(const std::string& name, fdds::TypeSupport type) {
    if (const auto it = topics_.find(name); it != topics_.end()) return it->second;
    type.register_type(participant_);
    fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("ROS topic " + name);
    topics_.emplace(name, t);
    return t;
  }

  fdds::Publisher* publisher() const { return publisher_; }
  fdds::Subscriber* subscriber() const { return subscriber_; }
  void on_destruction(std::function<void()> f) { cleanups_.push_back(std::move(f)); }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::deque<std::function<void()>> cleanups_;
};

// How many remote endpoints an endpoint has matched, to wait on.
class MatchCount {
 public:
  void set(int count) {
    std::lock_guard<std::mutex> lock(mutex_);
    count_ = count;
    changed_.notify_all();
  }
  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return count_ > 0; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int count_ = 0;
};

template <class PubSub>
class RosPublisher : public fdds::DataWriterListener {
 public:
  using T = typename PubSub::type;
  RosPublisher(RosParticipant& ros, const std::string& topic) {
    const fdds::DataWriterQos qos = rclcpp_default_qos(fdds::DATAWRITER_QOS_DEFAULT);
    writer_ = ros.publisher()->create_datawriter(ros.topic(topic, fdds::TypeSupport(new PubSub())), qos, this);
    if (writer_ == nullptr) throw std::runtime_error("ROS writer " + topic);
    ros.on_destruction([w = writer_] { w->set_listener(nullptr); });
  }
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_.set(s.current_count);
  }
  bool wait_for_match(std::chrono::milliseconds timeout) { return matched_.wait(timeout); }
  bool write(T& sample) { return writer_->write(&sample); }

 private:
  fdds::DataWriter* writer_ = nullptr;
  MatchCount matched_;
};

template <class PubSub>
class RosSubscription : public fdds::DataReaderListener {
 public:
  using T = typename PubSub::type;
  RosSubscription(RosParticipant& ros, const std::string& topic) {
    const fdds::DataReaderQos qos = rclcpp_default_qos(fdds::DATAREADER_QOS_DEFAULT);
    reader_ = ros.subscriber()->create_datareader(ros.topic(topic, fdds::TypeSupport(new PubSub())), qos, this);
    if (reader_ == nullptr) throw std::runtime_error("ROS reader " + topic);
    ros.on_destruction([r = reader_] { r->set_listener(nullptr); });
  }
  void on_data_available(fdds::DataReader* reader) override {
    T sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      samples_.push_back(sample);
      changed_.notify_all();
    }
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& s) override {
    matched_.set(s.current_count);
  }
  bool wait_for_match(std::chrono::milliseconds timeout) { return matched_.wait(timeout); }
  /// The first queued sample for which `accept` holds (earlier ones are
  /// dropped), waiting up to `timeout`.
  std::optional<T> wait_for(std::chrono::milliseconds timeout, const std::function<bool(const T&)>& accept) {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (true) {
      while (!samples_.empty()) {
        T s = std::move(samples_.front());
        samples_.pop_front();
        if (accept(s)) return s;
      }
      if (changed_.wait_until(lock, deadline) == std::cv_status::timeout && samples_.empty()) return std::nullopt;
    }
  }

 private:
  fdds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<T> samples_;
  MatchCount matched_;
};

}  // namespace safewalk::test
