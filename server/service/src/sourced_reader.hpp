// A reader of one safewalk topic that says which DDS writer wrote each
// sample (the writer's GUID, from SampleInfo::publication_handle) and when
// a writer stops being matched: what the server needs to tell two writers
// of the same robot id apart.
#pragma once

#include "safewalk/client/node.hpp"
#include "safewalk/client/topics.hpp"

#include "safewalkPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TopicDescription.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>

#include <functional>
#include <sstream>
#include <string>

namespace safewalk::service {

/// A DDS writer: its GUID.
using WriterId = eprosima::fastrtps::rtps::GUID_t;

/// "01.0f.1a.2b.3c.4d.5e.6f.70.81.92.a3|0.0.1.3", Fast DDS's GUID text.
inline std::string to_string(const WriterId& id) {
  std::ostringstream s;
  s << id;
  return s.str();
}

template <class T>
class SourcedReader : public eprosima::fastdds::dds::DataReaderListener {
 public:
  using Callback = std::function<void(T&&, const WriterId&)>;
  using Unmatched = std::function<void(const WriterId&)>;

  /// Reads T with the topic's reader profile of the node's QoS file; throws
  /// client::DdsError. The callbacks run on a Fast DDS thread.
  SourcedReader(client::Node& node, Callback on_sample, Unmatched on_unmatched)
      : on_sample_(std::move(on_sample)), on_unmatched_(std::move(on_unmatched)) {
    namespace fdds = eprosima::fastdds::dds;
    const char* topic = client::TopicTraits<T>::topic;
    const char* profile = client::TopicTraits<T>::reader_profile;
    // The topic and its type support (the client's, which no sample can
    // abort) are the node's; no other reader of it ever exists, so a
    // writer's match is a match with this reader.
    participant_ = node.participant();
    fdds::TopicDescription* description = node.template topic<T>();
    // The node's subscriber: its partition (DDS Security) is the node's.
    subscriber_ = node.subscriber();
    if (description == nullptr || subscriber_ == nullptr) throw client::DdsError(std::string("cannot subscribe to ") + topic);
    reader_ = subscriber_->create_datareader_with_profile(description, profile, this);
    if (reader_ == nullptr) {
      throw client::DdsError(std::string("cannot create a reader on ") + topic + " with profile " + profile + " of '" +
                             node.qos_file() + "'");
    }
  }
  ~SourcedReader() override {
    reader_->set_listener(nullptr);
    subscriber_->delete_datareader(reader_);
  }
  SourcedReader(const SourcedReader&) = delete;
  SourcedReader& operator=(const SourcedReader&) = delete;

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) on_sample_(std::move(sample), eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle));
      sample = T();
    }
  }
  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
    if (status.current_count_change < 0) on_unmatched_(eprosima::fastrtps::rtps::iHandle2GUID(status.last_publication_handle));
  }

 private:
  Callback on_sample_;
  Unmatched on_unmatched_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace safewalk::service
