// The ROS 2 types on the wire, byte by byte: samples serialized by the type
// support generated from idl/ros2/ (fastddsgen -typeros2) against CDR
// buffers written out here by hand, and the type names rmw_fastrtps expects.
//
// rmw_fastrtps (Humble and Jazzy) sends plain CDR, XCDR version 1, in the
// writer's byte order; here little endian. The rules used below:
// - a 4-byte encapsulation header first: 00 01 (CDR_LE) 00 00 (options);
// - alignment is counted from the first byte after that header;
// - a primitive of size n (1, 2, 4, 8) starts at a multiple of n (XCDR1
//   aligns 8-byte types to 8), the gap is padding;
// - a string is a uint32 length counting the closing NUL, then the
//   characters and the NUL;
// - a sequence is a uint32 element count, then the elements;
// - a struct is its members in order, no header of its own (final types).
#include "diagnostic_msgs/msg/DiagnosticArrayPubSubTypes.h"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

#include <fastdds/rtps/common/SerializedPayload.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace {

using Bytes = std::vector<std::uint8_t>;

// Little-endian bytes of the values below, spelled out.
void u32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void f64_bits(Bytes& b, std::uint64_t bits) {  // an IEEE 754 double given by its bit pattern
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
}
void chars(Bytes& b, const char* s) {  // the characters and the closing NUL
  for (const char* c = s; *c != '\0'; ++c) b.push_back(static_cast<std::uint8_t>(*c));
  b.push_back(0);
}
void zeros(Bytes& b, int n) { b.insert(b.end(), static_cast<std::size_t>(n), 0); }

constexpr std::uint64_t kBits0 = 0x0000000000000000;      // 0.0
constexpr std::uint64_t kBits1 = 0x3FF0000000000000;      // 1.0
constexpr std::uint64_t kBits0_5 = 0x3FE0000000000000;    // 0.5
constexpr std::uint64_t kBits1_5 = 0x3FF8000000000000;    // 1.5
constexpr std::uint64_t kBitsM2_25 = 0xC002000000000000;  // -2.25
constexpr std::uint64_t kBits2 = 0x4000000000000000;      // 2.0
constexpr std::uint64_t kBits3 = 0x4008000000000000;      // 3.0

template <class PubSub>
Bytes serialize(typename PubSub::type& sample) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return Bytes(payload.data, payload.data + payload.length);
}

geometry_msgs::msg::PoseStamped pose_stamped(std::int32_t sec, std::uint32_t nanosec, const char* frame, double x,
                                             double y, double qz, double qw) {
  geometry_msgs::msg::PoseStamped p;
  p.header().stamp().sec(sec);
  p.header().stamp().nanosec(nanosec);
  p.header().frame_id(frame);
  p.pose().position().x(x);
  p.pose().position().y(y);
  p.pose().position().z(0.0);
  p.pose().orientation().x(0.0);
  p.pose().orientation().y(0.0);
  p.pose().orientation().z(qz);
  p.pose().orientation().w(qw);
  return p;
}

TEST(ros2_cdr, pose_stamped_bytes) {
  auto sample = pose_stamped(-2, 500000000, "world", 1.5, -2.25, 0.5, 1.0);
  Bytes expected{0x00, 0x01, 0x00, 0x00};  // encapsulation: CDR little endian, no options
  // offset 0: header.stamp.sec, int32 -2 (two's complement)
  expected.insert(expected.end(), {0xFE, 0xFF, 0xFF, 0xFF});
  // offset 4: header.stamp.nanosec, uint32 500000000 = 0x1DCD6500
  expected.insert(expected.end(), {0x00, 0x65, 0xCD, 0x1D});
  // offset 8: header.frame_id, length 6 ("world" + NUL), characters at 12..17
  u32(expected, 6);
  chars(expected, "world");
  // offset 18: pose.position.x is a double: padding to offset 24
  zeros(expected, 6);
  f64_bits(expected, kBits1_5);    // 24: position.x
  f64_bits(expected, kBitsM2_25);  // 32: position.y
  f64_bits(expected, kBits0);      // 40: position.z
  f64_bits(expected, kBits0);      // 48: orientation.x
  f64_bits(expected, kBits0);      // 56: orientation.y
  f64_bits(expected, kBits0_5);    // 64: orientation.z
  f64_bits(expected, kBits1);      // 72: orientation.w; 80 bytes of data
  ASSERT_EQ(expected.size(), 4u + 80u);
  EXPECT_EQ(serialize<geometry_msgs::msg::PoseStampedPubSubType>(sample), expected);
}

TEST(ros2_cdr, path_bytes) {
  nav_msgs::msg::Path path;
  path.header().stamp().sec(3);
  path.header().stamp().nanosec(0);
  path.header().frame_id("map");
  path.poses().push_back(pose_stamped(3, 100000000, "", 1.0, 2.0, 0.0, 1.0));
  path.poses().push_back(pose_stamped(3, 200000000, "ab", 1.5, 3.0, 0.0, 1.0));

  Bytes expected{0x00, 0x01, 0x00, 0x00};
  u32(expected, 3);        // 0: header.stamp.sec
  u32(expected, 0);        // 4: header.stamp.nanosec
  u32(expected, 4);        // 8: header.frame_id length ("map" + NUL)
  chars(expected, "map");  // 12..15
  u32(expected, 2);        // 16: poses, 2 elements
  // poses[0] at 20 (its first member is 4-byte aligned: no padding)
  u32(expected, 3);                                           // 20: stamp.sec
  expected.insert(expected.end(), {0x00, 0xE1, 0xF5, 0x05});  // 24: nanosec 100000000 = 0x05F5E100
  u32(expected, 1);                                           // 28: frame_id length (NUL alone)
  chars(expected, "");                                        // 32
  zeros(expected, 7);                                         // 33 -> 40: align the double
  f64_bits(expected, kBits1);                                 // 40: position.x
  f64_bits(expected, kBits2);                                 // 48: position.y
  f64_bits(expected, kBits0);                                 // 56: position.z
  f64_bits(expected, kBits0);                                 // 64: orientation.x
  f64_bits(expected, kBits0);                                 // 72: orientation.y
  f64_bits(expected, kBits0);                                 // 80: orientation.z
  f64_bits(expected, kBits1);                                 // 88: orientation.w
  // poses[1] at 96
  u32(expected, 3);                                           // 96: stamp.sec
  expected.insert(expected.end(), {0x00, 0xC2, 0xEB, 0x0B});  // 100: nanosec 200000000 = 0x0BEBC200
  u32(expected, 3);                                           // 104: frame_id length ("ab" + NUL)
  chars(expected, "ab");                                      // 108..110
  zeros(expected, 1);                                         // 111 -> 112: align the double
  f64_bits(expected, kBits1_5);                               // 112: position.x
  f64_bits(expected, kBits3);                                 // 120: position.y
  f64_bits(expected, kBits0);                                 // 128: position.z
  f64_bits(expected, kBits0);                                 // 136: orientation.x
  f64_bits(expected, kBits0);                                 // 144: orientation.y
  f64_bits(expected, kBits0);                                 // 152: orientation.z
  f64_bits(expected, kBits1);                                 // 160: orientation.w; 168 bytes of data
  ASSERT_EQ(expected.size(), 4u + 168u);
  EXPECT_EQ(serialize<nav_msgs::msg::PathPubSubType>(path), expected);
}

TEST(ros2_cdr, diagnostic_status_level_is_one_octet) {
  diagnostic_msgs::msg::DiagnosticArray array;
  array.header().frame_id("");
  diagnostic_msgs::msg::DiagnosticStatus status;
  status.level(diagnostic_msgs::msg::DiagnosticStatus_Constants::WARN);
  status.name("n");
  array.status().push_back(status);
  Bytes expected{0x00, 0x01, 0x00, 0x00};
  u32(expected, 0);       // 0: stamp.sec
  u32(expected, 0);       // 4: stamp.nanosec
  u32(expected, 1);       // 8: frame_id length
  chars(expected, "");    // 12
  zeros(expected, 3);     // 13 -> 16: align the uint32 count
  u32(expected, 1);       // 16: status, 1 element
  expected.push_back(1);  // 20: level, one octet (WARN)
  zeros(expected, 3);     // 21 -> 24: align the name's length
  u32(expected, 2);       // 24: name length ("n" + NUL)
  chars(expected, "n");   // 28..29
  zeros(expected, 2);     // 30 -> 32
  u32(expected, 1);       // 32: message length
  chars(expected, "");    // 36
  zeros(expected, 3);     // 37 -> 40
  u32(expected, 1);       // 40: hardware_id length
  chars(expected, "");    // 44
  zeros(expected, 3);     // 45 -> 48
  u32(expected, 0);       // 48: values, 0 elements; 52 bytes of data
  ASSERT_EQ(expected.size(), 4u + 52u);
  EXPECT_EQ(serialize<diagnostic_msgs::msg::DiagnosticArrayPubSubType>(array), expected);
}

TEST(ros2_cdr, round_trip_of_a_marker_array) {
  visualization_msgs::msg::MarkerArray in;
  visualization_msgs::msg::Marker m;
  m.header().frame_id("world");
  m.ns("ns");
  m.id(7);
  m.type(visualization_msgs::msg::Marker_Constants::LINE_STRIP);
  m.points().resize(3);
  m.points()[2].x(4.5);
  m.text("hello");
  m.mesh_file().data() = {1, 2, 3};
  m.mesh_use_embedded_materials(true);
  in.markers().push_back(m);
  visualization_msgs::msg::MarkerArrayPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
  ASSERT_TRUE(type.serialize(&in, &payload));
  visualization_msgs::msg::MarkerArray out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out, in);
}

// The names rmw_fastrtps registers (<pkg>::msg::dds_::<Name>_) and no key:
// ROS 2 topics are unkeyed.
TEST(ros2_cdr, type_names_as_rmw_fastrtps) {
  const std::pair<std::string, std::unique_ptr<eprosima::fastdds::dds::TopicDataType>> types[] = {
      {"geometry_msgs::msg::dds_::PoseStamped_", std::make_unique<geometry_msgs::msg::PoseStampedPubSubType>()},
      {"nav_msgs::msg::dds_::Path_", std::make_unique<nav_msgs::msg::PathPubSubType>()},
      {"visualization_msgs::msg::dds_::MarkerArray_",
       std::make_unique<visualization_msgs::msg::MarkerArrayPubSubType>()},
      {"diagnostic_msgs::msg::dds_::DiagnosticArray_",
       std::make_unique<diagnostic_msgs::msg::DiagnosticArrayPubSubType>()},
      {"tf2_msgs::msg::dds_::TFMessage_", std::make_unique<tf2_msgs::msg::TFMessagePubSubType>()},
  };
  for (const auto& [name, type] : types) {
    EXPECT_EQ(type->getName(), name);
    EXPECT_FALSE(type->m_isGetKeyDefined) << name;
  }
}

}  // namespace
