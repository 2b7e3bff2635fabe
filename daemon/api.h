// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <accelcal/wire.h>

/*
 * The names that accelcald, calib-wizard, packaging and other applications
 * share.  Part of the daemon's public surface (daemon/public/, README
 * "Layout"): tools/ may include it, and base/, fit/ and capture/, and nothing
 * else of daemon/.  The D-Bus interface itself is specified by
 * conf/io.accelcal.Calibrator1.xml and the socket protocol (whose version
 * the HELLO line carries) by docs/socket-protocol.md, its wire format by
 * include/accelcal/wire.h.
 */
namespace accel::api {

inline constexpr const char* kBusName = "io.accelcal.Calibrator1";
inline constexpr const char* kObjectPath = "/io/accelcal/Calibrator1";
inline constexpr const char* kSensorInterface = "io.accelcal.Calibrator1.Sensor";
inline constexpr const char* kWizardInterface = "io.accelcal.Calibrator1.Wizard";

inline constexpr const char* kErrorBusy = "io.accelcal.Calibrator1.Error.Busy";
inline constexpr const char* kErrorNotAuthorized = "io.accelcal.Calibrator1.Error.NotAuthorized";
inline constexpr const char* kErrorInvalidArgs = "io.accelcal.Calibrator1.Error.InvalidArgs";
inline constexpr const char* kErrorNoDevice = "io.accelcal.Calibrator1.Error.NoDevice";
inline constexpr const char* kErrorInvalidState = "io.accelcal.Calibrator1.Error.InvalidState";
inline constexpr const char* kErrorRejected = "io.accelcal.Calibrator1.Error.Rejected";
inline constexpr const char* kErrorStoreFailed = "io.accelcal.Calibrator1.Error.StoreFailed";

inline constexpr const char* kPolkitActionCalibrate = "io.accelcal.calibrate";

inline constexpr const char* kDefaultSocketPath = ACCELCAL_WIRE_DEFAULT_SOCKET;
inline constexpr const char* kDefaultCalibrationPath = "/etc/accelcal/calibration/calibration.conf";
inline constexpr const char* kDefaultConfigPath = "/etc/accelcal/accelcald.conf";

} // namespace accel::api
