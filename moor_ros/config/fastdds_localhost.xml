<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Copyright 2026 moor_ros maintainers
  Licensed under the Apache License, Version 2.0

  Fast DDS (2.14, as shipped with ROS 2 Jazzy) profile that keeps DDS on this machine.

  * The built-in transports (UDPv4 on every interface + shared memory) are replaced by one
    UDPv4 transport whose interface whitelist holds only 127.0.0.1.
  * Discovery is announced by unicast to 127.0.0.1 (initial peers), because multicast on the
    loopback interface is not reliable everywhere.
  * Receive sockets ask for 4 MiB of buffer (the kernel default is about 208 KiB): at 20,000
    small messages per second a recorder that is briefly descheduled otherwise finds datagrams
    dropped by the kernel (RcvbufErrors in /proc/net/snmp). Linux caps the request at
    net.core.rmem_max (4 MiB on the machines this was measured on).

  Use it with: FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/this/file (moor_ros.ros.dds does it).
  To run across machines, add this host's address to interfaceWhiteList and the other host's
  address to initialPeersList.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>moor_ros_udpv4_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- initial peers: participant ids 0..31 on each peer address get the announcements -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="moor_ros_loopback_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>moor_ros_udpv4_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
