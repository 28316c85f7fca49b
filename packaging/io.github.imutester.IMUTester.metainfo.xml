<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.github.imutester.IMUTester</id>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>GPL-3.0-or-later</project_license>
  <name>IMUTester</name>
  <summary>Characterise inertial sensor noise with Allan deviation plots</summary>
  <description>
    <p>
      IMUTester Desktop reads an IMUTester board (accelerometer, gyroscope and magnetometer) over a
      USB serial port, or a recording, and draws live time series and log-log Allan deviation plots
      with confidence intervals, as the reference tools compute them.
    </p>
    <p>
      It warns when a sensor is polled faster than it refreshes its output, a trap that bends the
      Allan plot out of shape, and repairs the series. It fits the noise terms in datasheet units,
      records every session to disk, and exports plot images.
    </p>
  </description>
  <launchable type="desktop-id">io.github.imutester.IMUTester.desktop</launchable>
  <developer_name>The IMUTester developers</developer_name>
  <categories>
    <category>Science</category>
    <category>Engineering</category>
    <category>Electronics</category>
  </categories>
  <provides>
    <binary>imutester</binary>
    <binary>imutester-cli</binary>
    <binary>imutester-sim</binary>
  </provides>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" date="2026-12-13">
      <description>
        <p>First release: the statistics engine, the board link, the desktop app.</p>
      </description>
    </release>
  </releases>
</component>
