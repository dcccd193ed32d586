<?xml version="1.0" encoding="UTF-8"?>
<!-- Keeps all DDS traffic on this machine's loopback: used by the tests, benchmarks and demos.
     Real deployments use Cyclone's defaults or their own file (CYCLONEDDS_URI). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
