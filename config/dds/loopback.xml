<?xml version="1.0" encoding="UTF-8"?>
<!-- slict's default Cyclone DDS configuration (every executable and test uses it unless given another
     with dds-config): loopback only. Interface lo, no multicast, unicast discovery to 127.0.0.1, and
     64 kB messages (large keyframe clouds fragment into fewer, larger packets: notes in docs/dds.md).
     A packet capture of a run with this file shows traffic on lo only. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
