<!DOCTYPE node PUBLIC "-//freedesktop//DTD D-BUS Object Introspection 1.0//EN"
 "http://www.freedesktop.org/standards/dbus/1.0/introspect.dtd">
<!-- SPDX-License-Identifier: LGPL-2.1-or-later -->
<!--
  accelcald's D-Bus interface: bus name io.accelcal.Calibrator1 on the system
  bus, object /io/accelcal/Calibrator1.  This file is the reference: a test
  (tests/bus/test_dbus_api.py) checks it against the running daemon's
  Introspect output.  docs/dbus-api.md explains every member.

  Errors are io.accelcal.Calibrator1.Error.{Busy, NotAuthorized, InvalidArgs,
  NoDevice, InvalidState, Rejected, StoreFailed}, each with a message that
  says what went wrong.  Reading is open to everyone; Start, Save, Reset and
  Restore change the calibration and need uid 0 or polkit action
  io.accelcal.calibrate.
-->
<node name="/io/accelcal/Calibrator1">
  <!-- The sensor and the calibration in effect. -->
  <interface name="io.accelcal.Calibrator1.Sensor">
    <!-- IIO device name, e.g. "mpu6050". -->
    <property name="Device" type="s" access="read"/>
    <!-- libiio context URI, e.g. "local:". -->
    <property name="Uri" type="s" access="read"/>
    <!-- "streaming" (samples flow), "waiting-for-samples" (the device
         opened, e.g. after a replug or a wake-up, and its first samples have
         not arrived yet), "idle" (nobody reads it: the sensor is off, see
         idle-timeout; the next client or GetReading starts it), "no-device"
         or "error". -->
    <property name="State" type="s" access="read"/>
    <!-- Samples per second, as the driver runs. -->
    <property name="SampleRate" type="d" access="read"/>
    <!-- in_accel_scale: m/s^2 per count. -->
    <property name="Scale" type="d" access="read"/>
    <!-- True when a valid calibration is applied. -->
    <property name="Calibrated" type="b" access="read"/>
    <!-- S, 9 values, row-major, dimensionless (identity when uncalibrated). -->
    <property name="Matrix" type="ad" access="read"/>
    <!-- O, 3 values, m/s^2. -->
    <property name="Offset" type="ad" access="read"/>
    <!-- When the calibration was made, µs since the epoch (0: none). -->
    <property name="CalibratedAt" type="t" access="read"/>
    <!-- Local g, m/s^2: the calibration's, else the configured one. -->
    <property name="Gravity" type="d" access="read"/>
    <!-- Local g, m/s^2, that a session started without g uses: accelcald.conf's, else 9.80665. -->
    <property name="ConfiguredGravity" type="d" access="read"/>
    <!-- Where ConfiguredGravity comes from: "value" (gravity), "location" (latitude/altitude) or "standard". -->
    <property name="GravitySource" type="s" access="read"/>
    <!-- The calibration's id ("" when uncalibrated). -->
    <property name="CalibrationId" type="s" access="read"/>
    <!-- Why the stored calibration is not applied ("" when it is or none exists). -->
    <property name="CalibrationError" type="s" access="read"/>
    <!-- Path of the readings socket. -->
    <property name="ReadingsSocket" type="s" access="read"/>
    <!-- The drift watch: RMS of |a| - g in mg over the board's natural rests with the
         calibration in effect, one value per orientation (NaN until a rest is seen, and
         while uncalibrated).  Always on; starts afresh with every calibration. -->
    <property name="Drift" type="d" access="read"/>
    <!-- The rests Drift rests on (the last three per orientation). -->
    <property name="DriftStillPeriods" type="u" access="read"/>
    <!-- The orientations among them (at most 24). -->
    <property name="DriftOrientations" type="u" access="read"/>
    <!-- Start of the oldest of those rests, µs since the epoch (0: none). -->
    <property name="DriftSince" type="t" access="read"/>
    <!-- drift-bound, mg: recalibration is advised above it in 3 or more orientations. -->
    <property name="DriftBound" type="d" access="read"/>
    <!-- Why recalibration is advised ("" until it is): RecalibrationAdvised's reason. -->
    <property name="DriftAdvice" type="s" access="read"/>
    <!-- The die temperature, degC (NaN: no device or no temperature channel).
         Announced when it moved by 0.1 degC, at most once a second. -->
    <property name="Temperature" type="d" access="read"/>
    <!-- The die temperature the calibration was made at, degC (NaN: unknown). -->
    <property name="CalibrationTemperature" type="d" access="read"/>
    <!-- The gyro's scale factors K (x, y, z) and misalignment T (9, row-major, ones on its
         diagonal) applied: W = T K (v - GyroBias).  Empty when the calibration has none. -->
    <property name="GyroScale" type="ad" access="read"/>
    <property name="GyroMisalignment" type="ad" access="read"/>
    <!-- The gyro's bias subtracted from every gyro reading now, rad/s (x, y, z). -->
    <property name="GyroBias" type="ad" access="read"/>
    <!-- Where GyroBias comes from: "estimate" (the board's natural rests), "calibration" or "none". -->
    <property name="GyroBiasSource" type="s" access="read"/>
    <!-- The gyro's bias measured over the board's natural rests, rad/s (NaN: none yet). -->
    <property name="GyroBiasEstimate" type="ad" access="read"/>
    <!-- The rests that agree on GyroBiasEstimate (it is subtracted from 3). -->
    <property name="GyroBiasEstimateRests" type="u" access="read"/>
    <!-- True when the gyro's bias is compensated for temperature: the calibration's
         [gyro-thermal] b(T) (SetGyroThermalDrift) is applied at each sample's die temperature. -->
    <property name="GyroThermalCompensation" type="b" access="read"/>
    <!-- The newest sample: A = S (V - O) and V, m/s^2, and the driver's timestamp. -->
    <method name="GetReading">
      <arg name="corrected" type="(ddd)" direction="out"/>
      <arg name="uncorrected" type="(ddd)" direction="out"/>
      <arg name="timestamp_ns" type="t" direction="out"/>
    </method>
    <!-- Back to uncalibrated (identity); removes the stored calibration, which stays in the history. Authorized; Busy while another caller's session runs. -->
    <method name="Reset"/>
    <!-- Drift exceeded DriftBound in 3 or more orientations: once per calibration. -->
    <signal name="RecalibrationAdvised">
      <arg name="reason" type="s"/>
    </signal>
    <!-- Thermal compensation (calib-wizard thermal): stores the offset's drift
         O(T) = O + c1 (T - reference_c) + c2 (T - reference_c)^2 per axis (m/s^2,
         held at the fitted range min_c..max_c, degC) with the calibration in
         effect and applies it at each sample's temperature.  Empty c1 and c2
         remove it.  Authorized like Save. -->
    <method name="SetThermalDrift">
      <arg name="reference_c" type="d" direction="in"/>
      <arg name="min_c" type="d" direction="in"/>
      <arg name="max_c" type="d" direction="in"/>
      <arg name="c1" type="ad" direction="in"/>
      <arg name="c2" type="ad" direction="in"/>
    </method>
    <!-- Thermal compensation of the gyro (calib-wizard thermal): stores the bias's
         drift b(T) = b + c1 (T - reference_c) + c2 (T - reference_c)^2 per axis (rad/s,
         held at min_c..max_c, degC) with the calibration in effect, as SetThermalDrift
         does for the offset, in the store's [gyro-thermal].  Empty c1 and c2 remove it.
         Authorized like Save. -->
    <method name="SetGyroThermalDrift">
      <arg name="reference_c" type="d" direction="in"/>
      <arg name="min_c" type="d" direction="in"/>
      <arg name="max_c" type="d" direction="in"/>
      <arg name="c1" type="ad" direction="in"/>
      <arg name="c2" type="ad" direction="in"/>
    </method>
    <!-- The history, newest first: per entry id s, created t (µs), device s, method s, scale d, gravity d, matrix ad, offset ad, metrics a{sd}, current b, and temperature d (°C, the die during the poses) when known; and one sentence per history file skipped (unreadable, not a regular file, too large, not a calibration). -->
    <method name="ListHistory">
      <arg name="entries" type="aa{sv}" direction="out"/>
      <arg name="skipped" type="as" direction="out"/>
    </method>
    <!-- The drift watch's estimate over time, oldest first: when it took each value (t, µs since the epoch) and the value (d, mg RMS of |a| - g, as Drift).  In memory, since the calibration in use was taken; at most 256 points, thinned by half when full. -->
    <method name="DriftHistory">
      <arg name="points" type="a(td)" direction="out"/>
    </method>
    <!-- Make the history's entry ID (or a unique prefix of at least 4 characters) the calibration in use, as Save does. Authorized like Save; Busy while another caller's session runs. -->
    <method name="Restore">
      <arg name="id" type="s" direction="in"/>
    </method>
  </interface>

  <!-- The calibration wizard: one session at a time, owned by its caller. -->
  <interface name="io.accelcal.Calibrator1.Wizard">
    <!-- "idle", "waiting", "capturing", "review" or "failed". -->
    <property name="State" type="s" access="read"/>
    <!-- The pose asked for, 1-based (0: none). -->
    <property name="Pose" type="u" access="read"/>
    <!-- Poses in the session's design (0 when idle). -->
    <property name="PoseCount" type="u" access="read"/>
    <!-- 0..1 within the capture in progress. -->
    <property name="Progress" type="d" access="read"/>
    <!-- Unique bus name of the session's owner ("" when idle). -->
    <property name="Owner" type="s" access="read"/>
    <!-- Why the last pose was rejected or the fit failed ("" when none); kept after the session ends, cleared when the next one starts. -->
    <property name="LastError" type="s" access="read"/>
    <!-- Options: poses u (9, 12, 18), seconds d, g d or latitude d + altitude d, auto b, order s ("guided" or "any"). Authorized. -->
    <method name="Start">
      <arg name="options" type="a{sv}" direction="in"/>
    </method>
    <!-- Capture pose N now (0: whichever pose the board is in). -->
    <method name="Capture">
      <arg name="pose" type="u" direction="in"/>
    </method>
    <!-- In review: grow the session to the N-pose design (9 to 12 keeps every number); the poses added are asked for next. -->
    <method name="Extend">
      <arg name="poses" type="u" direction="in"/>
    </method>
    <!-- Fit the captured poses: one key, report s, the JSON report (S, O, every metric, the poses). -->
    <method name="Fit">
      <arg name="result" type="a{sv}" direction="out"/>
    </method>
    <!-- Store the fit atomically and apply it at once. Authorized. -->
    <method name="Save"/>
    <method name="Cancel"/>
    <!-- Write the captured poses as an accelcal-capture/1 document into a regular file the caller opened for writing; the daemon opens no path. -->
    <method name="ExportCapture">
      <arg name="file" type="h" direction="in"/>
    </method>
    <!-- How to hold the board for pose N of the session's (or the default) design. -->
    <method name="DescribePose">
      <arg name="pose" type="u" direction="in"/>
      <arg name="label" type="s" direction="out"/>
      <arg name="instruction" type="s" direction="out"/>
      <arg name="direction" type="ad" direction="out"/>
    </method>
    <signal name="PoseCaptured">
      <arg name="pose" type="u"/>
    </signal>
    <signal name="PoseRejected">
      <arg name="pose" type="u"/>
      <arg name="reason" type="s"/>
    </signal>
    <signal name="Progress">
      <arg name="fraction" type="d"/>
    </signal>
    <signal name="Finished">
      <arg name="ok" type="b"/>
      <arg name="message" type="s"/>
    </signal>
  </interface>
</node>
