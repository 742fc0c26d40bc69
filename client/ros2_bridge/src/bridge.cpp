// safewalk::ros2_bridge::Bridge on the Fast DDS 2.9 DCPS API.
#include "safewalk/ros2_bridge/bridge.hpp"

#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <iostream>
#include <optional>

namespace fdds = eprosima::fastdds::dds;

namespace safewalk::ros2_bridge {

namespace {

// The generated type support, with any exception of deserialize() (a
// malformed sample from the network: BadParamException, std::bad_alloc)
// rejecting the sample instead of escaping from a Fast DDS thread.
template <class PubSub>
class GuardedType : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (const std::exception&) {
      return false;
    }
  }
};

fdds::Topic* make_topic(fdds::DomainParticipant* participant, const char* name, fdds::TypeSupport type) {
  if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
    throw client::DdsError(std::string("cannot register type ") + type.get_type_name() + " for " + name);
  }
  fdds::Topic* topic = participant->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw client::DdsError(std::string("cannot create topic ") + name);
  return topic;
}

// The QoS of an rclcpp default publisher / subscription as rmw_fastrtps
// creates it (rmw_qos_profile_default with a depth): reliable, volatile,
// keep last `depth`, preallocated-with-realloc history, no data sharing.
template <class Qos>
Qos ros_qos(Qos qos, int depth) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  qos.data_sharing().off();
  return qos;
}

// ... and a publisher's writer publishes asynchronously.
fdds::DataWriterQos ros_writer_qos(int depth) {
  fdds::DataWriterQos qos = ros_qos(fdds::DATAWRITER_QOS_DEFAULT, depth);
  qos.publish_mode().kind = eprosima::fastrtps::ASYNCHRONOUS_PUBLISH_MODE;
  return qos;
}

// A ROS 2 topic's writer.
template <class T, class PubSub>
class RosWriter {
 public:
  RosWriter(fdds::DomainParticipant* participant, fdds::Publisher* publisher, const char* name,
            int depth = kRosHistoryDepth)
      : name_(name) {
    fdds::Topic* topic = make_topic(participant, name, fdds::TypeSupport(new GuardedType<PubSub>()));
    writer_ = publisher->create_datawriter(topic, ros_writer_qos(depth));
    if (writer_ == nullptr) throw client::DdsError(std::string("cannot create the writer of ") + name);
  }
  void write(T& sample) {
    if (!writer_->write(&sample)) {
      std::cerr << "safewalk-ros2-bridge: writing " << name_ << " failed\n";
    }
  }

 private:
  const char* name_;
  fdds::DataWriter* writer_ = nullptr;
};

// The participant of the ROS 2 side under DDS Security: a plain one (no
// credentials, no partition), since ROS 2 nodes without SROS 2 credentials
// of this deployment's CA could not talk to the secure one. Deletes what it
// contains at destruction.
class PlainParticipant {
 public:
  explicit PlainParticipant(int domain) {
    fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
    qos.name("safewalk-ros2-bridge (ROS 2 side)");
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    if (participant_ == nullptr) throw client::DdsError("cannot create the ROS 2 side's participant");
  }
  ~PlainParticipant() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  PlainParticipant(const PlainParticipant&) = delete;
  PlainParticipant& operator=(const PlainParticipant&) = delete;
  fdds::DomainParticipant* get() const { return participant_; }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
};

}  // namespace

struct Bridge::Impl {
  MessageOptions options;
  client::Node node;
  // Under DDS Security the ROS 2 side has its own plain participant
  // (docs/security.md, "The ROS 2 bridge"); without, it shares the node's.
  std::unique_ptr<PlainParticipant> ros_participant;
  client::Writer<safewalk::WalkGoal> goals;
  client::Reader<safewalk::WalkPlan> plans;
  client::Reader<safewalk::CrowdObservation> crowds;
  client::Reader<safewalk::ServerDiagnostics> server_diagnostics;

  fdds::Publisher* ros_publisher = nullptr;
  fdds::Subscriber* ros_subscriber = nullptr;
  fdds::DataReader* goal_poses = nullptr;
  using PathWriter = RosWriter<nav_msgs::msg::Path, nav_msgs::msg::PathPubSubType>;
  using MarkersWriter = RosWriter<visualization_msgs::msg::MarkerArray, visualization_msgs::msg::MarkerArrayPubSubType>;
  using DiagnosticsWriter =
      RosWriter<diagnostic_msgs::msg::DiagnosticArray, diagnostic_msgs::msg::DiagnosticArrayPubSubType>;
  std::unique_ptr<PathWriter> path_out;
  std::unique_ptr<MarkersWriter> footsteps_out, people_out;
  std::unique_ptr<DiagnosticsWriter> diagnostics_out;
  using TfWriter = RosWriter<tf2_msgs::msg::TFMessage, tf2_msgs::msg::TFMessagePubSubType>;
  std::unique_ptr<TfWriter> tf_out;

  std::optional<safewalk::CrowdObservation> crowd;
  std::optional<safewalk::ServerDiagnostics> server;
  std::optional<safewalk::WalkPlan> last_plan;
  BridgeCounters counters;
  std::uint64_t goal_seq = 0;
  std::uint64_t plans_published = 0;

  Impl(int domain, const MessageOptions& o, const std::string& qos_file, const std::string& security_dir)
      : options(o),
        node(domain, client::NodeOptions{qos_file, security_dir, o.robot_id}),
        ros_participant(security_dir.empty() ? nullptr : std::make_unique<PlainParticipant>(domain)),
        goals(node),
        plans(node),
        crowds(node),
        server_diagnostics(node) {
    fdds::DomainParticipant* participant = ros_participant ? ros_participant->get() : node.participant();
    ros_publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    ros_subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (ros_publisher == nullptr || ros_subscriber == nullptr) {
      throw client::DdsError("cannot create the ROS 2 publisher/subscriber");
    }
    fdds::Topic* goal_topic = make_topic(
        participant, kGoalPoseTopic, fdds::TypeSupport(new GuardedType<geometry_msgs::msg::PoseStampedPubSubType>()));
    goal_poses = ros_subscriber->create_datareader(goal_topic, ros_qos(fdds::DATAREADER_QOS_DEFAULT, kRosHistoryDepth));
    if (goal_poses == nullptr) throw client::DdsError(std::string("cannot create the reader of ") + kGoalPoseTopic);
    path_out = std::make_unique<PathWriter>(participant, ros_publisher, kComPathTopic);
    footsteps_out = std::make_unique<MarkersWriter>(participant, ros_publisher, kFootstepsTopic);
    people_out = std::make_unique<MarkersWriter>(participant, ros_publisher, kPeopleTopic);
    diagnostics_out = std::make_unique<DiagnosticsWriter>(participant, ros_publisher, kDiagnosticsTopic);
    tf_out = std::make_unique<TfWriter>(participant, ros_publisher, kTfTopic, kTfHistoryDepth);
  }

  // The node's participant (or ros_participant) deletes every entity it
  // contains (the ROS ones too).

  void forward_goal_poses() {
    geometry_msgs::msg::PoseStamped pose;
    fdds::SampleInfo info;
    while (goal_poses->take_next_sample(&pose, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::string why;
      if (auto goal = goal_from_pose(pose, options, goal_seq + 1, &why)) {
        ++goal_seq;
        try {
          goals.write(*goal);
          ++counters.goals_forwarded;
          counters.last_refusal.clear();
        } catch (const client::DdsError& e) {  // the bridge goes on; the next pose may pass
          std::cerr << "safewalk-ros2-bridge: " << e.what() << '\n';
        }
      } else {
        ++counters.goals_refused;
        counters.last_refusal = why;
        std::cerr << "safewalk-ros2-bridge: " << why << '\n';
        publish_diagnostics(pose.header().stamp());
      }
    }
  }

  void publish_diagnostics(const builtin_interfaces::msg::Time& stamp) {
    auto array = diagnostics(last_plan ? &*last_plan : nullptr, server ? &*server : nullptr, counters, options, stamp);
    diagnostics_out->write(array);
  }

  void publish(const safewalk::WalkPlan& plan) {
    auto path = com_path(plan, options);
    path_out->write(path);
    auto steps = footstep_markers(plan, options);
    footsteps_out->write(steps);
    auto bodies = people_markers(crowd ? &*crowd : nullptr, plan, options);
    people_out->write(bodies);
    auto transform = com_transform(plan, options);
    if (!transform.transforms().empty()) tf_out->write(transform);
    publish_diagnostics(to_ros_time(plan.stamp()));
    ++plans_published;
  }

  void spin_once(client::Duration timeout) {
    auto plan = plans.wait_for_sample(timeout);
    // Everything that arrived before the plan is taken before it is published.
    forward_goal_poses();
    while (auto c = crowds.take()) {
      if (c->robot_id() == options.robot_id) crowd = std::move(*c);
    }
    while (auto d = server_diagnostics.take()) {
      if (d->robot_id() == options.robot_id) server = std::move(*d);
    }
    while (plan) {
      if (plan->robot_id() == options.robot_id) {
        last_plan = std::move(*plan);
        publish(*last_plan);
      }
      plan = plans.take();
    }
  }
};

Bridge::Bridge(int domain, const MessageOptions& options, const std::string& qos_file,
               const std::string& security_dir)
    : impl_(std::make_unique<Impl>(domain, options, qos_file, security_dir)) {}
Bridge::~Bridge() = default;

void Bridge::spin_once(client::Duration timeout) { impl_->spin_once(timeout); }
const BridgeCounters& Bridge::counters() const { return impl_->counters; }
std::uint64_t Bridge::plans() const { return impl_->plans_published; }

}  // namespace safewalk::ros2_bridge
