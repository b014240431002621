<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on this machine only: the loopback interface, no multicast, discovery by
     unicast to 127.0.0.1 (participant indices 0..20 probed). The tests and
     tools/run-distributed.sh use it:  CYCLONEDDS_URI=file://$PWD/config/dds/loopback.xml
     For a real network point CYCLONEDDS_URI at a file naming that interface (or unset it:
     Cyclone's default picks one interface and uses multicast discovery). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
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
