<?xml version="1.0" encoding="UTF-8"?>
<!-- slict over a LAN: an example for several machines (never used by the tests). Copy it, put in the network
     interface of this machine and the address of every other machine that runs a slict process, and give the
     copy to each executable with dds-config. Multicast stays off (many wireless networks drop it); discovery
     is unicast to the listed peers. Every machine needs the same domain id.

     Robot (odometry) at 192.168.10.21, server (map and loop servers) at 192.168.10.5:
       robot:   slict_odometry   config config/sim.yaml domain 7 dds-config lan.xml
       server:  slict_map_server config config/sim.yaml domain 7 dds-config lan.xml out run/
                slict_loop_server config config/sim.yaml domain 7 dds-config lan.xml
     (each option written with two leading dashes). The tests run this shape inside two network namespaces
     joined by a veth pair (tests/dds/test_netns.cpp). With DDS Security off, anyone on the network can read
     and write these topics. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0"/>  <!-- this machine's interface towards the others -->
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="192.168.10.5"/>   <!-- the server -->
        <Peer address="192.168.10.21"/>  <!-- a robot; one line per machine -->
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
