<?xml version="1.0" encoding="UTF-8"?>
<!--
  safewalk QoS profiles (Fast DDS 2.9 XML). The single place where the QoS of
  the four topics is set; docs/dds.md explains each choice.

  Used by safewalk::client::Node (and so by safewalk-server, safewalk-listen,
  safewalk-sim). Found, in order: an explicit path, $SAFEWALK_QOS_FILE, the
  copy in the source tree's config/ baked in at build time.

  Topic            writer profile                 reader profile
  safewalk/robot_state  safewalk_robot_state_writer    safewalk_robot_state_reader
  safewalk/crowd        safewalk_crowd_writer          safewalk_crowd_reader
  safewalk/goal         safewalk_goal_writer           safewalk_goal_reader
  safewalk/plan         safewalk_plan_writer           safewalk_plan_reader
  safewalk/diagnostics  safewalk_diagnostics_writer    safewalk_diagnostics_reader

  Every sequence/string of the IDL is unbounded; fastddsgen sizes its
  preallocated payloads for 100 elements / 255 characters, so every endpoint
  uses PREALLOCATED_WITH_REALLOC: a larger sample (a crowd of 100000 people)
  gets a larger buffer instead of being refused.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>

    <!-- UDPv4 only: Fast DDS 2.9's shared-memory transport loses the
         samples sent to a participant killed and started again on the same
         host (docs/dds.md, "Transports"). -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>safewalk_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="safewalk_participant">
      <rtps>
        <name>safewalk</name>
        <userTransports><transport_id>safewalk_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- ===== safewalk/robot_state: lockstep input, no loss ===== -->
    <!-- Reliable + volatile: a state is only meaningful now; a late server
         must not plan from old states. Depth 8 absorbs a burst (the server
         takes every sample at once and queues it, so none is replaced). -->
    <data_writer profile_name="safewalk_robot_state_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Heartbeats (only sent while a sample is unacknowledged): a lost
           packet is repaired, and wait_for_acknowledgments() returns,
           within ~20 ms instead of the 3 s default. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="safewalk_robot_state_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== safewalk/crowd: latest observation wins ===== -->
    <!-- Reliable, volatile, keep last 1: only the newest observation matters
         (a newer one supersedes an unsent older one), but it must arrive:
         a crowd is large and fragmented, and best effort would drop the
         whole sample on one lost fragment, and lockstep runs need the
         crowd of period k to reach the server before state k
         (DataWriter::wait_for_acknowledgments, see docs/dds.md). -->
    <data_writer profile_name="safewalk_crowd_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Heartbeats (only sent while a sample is unacknowledged): a lost
           packet is repaired, and wait_for_acknowledgments() returns,
           within ~20 ms instead of the 3 s default. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="safewalk_crowd_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== safewalk/goal: the standing order ===== -->
    <!-- Reliable + transient local + keep last 1: a server started after the
         operator still gets the current goal. -->
    <data_writer profile_name="safewalk_goal_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Heartbeats (only sent while a sample is unacknowledged): a lost
           packet is repaired, and wait_for_acknowledgments() returns,
           within ~20 ms instead of the 3 s default. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="safewalk_goal_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== safewalk/plan: the answer, last one for late joiners ===== -->
    <!-- Reliable + transient local + keep last 1: a listener, recorder or a
         robot that reconnects gets the last plan at once. Keep last 1 means
         a subscriber sees every plan only in lockstep (one state in flight),
         which is the service's contract. -->
    <data_writer profile_name="safewalk_plan_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <!-- Heartbeats (only sent while a sample is unacknowledged): a lost
           packet is repaired, and wait_for_acknowledgments() returns,
           within ~20 ms instead of the 3 s default. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="safewalk_plan_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- ===== safewalk/diagnostics: the server's statistics, every few s ===== -->
    <!-- Reliable + transient local, depth 1: a late monitor gets the latest
         report at once. Asynchronous publication: the planning thread never
         waits on a slow monitor. -->
    <data_writer profile_name="safewalk_diagnostics_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="safewalk_diagnostics_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

  </profiles>
</dds>
