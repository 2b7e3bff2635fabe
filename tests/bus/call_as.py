# SPDX-License-Identifier: LGPL-2.1-or-later
"""Runs a few D-Bus calls on one connection and prints what happened, as
JSON.  accelcal_bus.call_as() runs it under another uid (setpriv), so that
a test can see what the daemon does for an unprivileged caller.

    python3 call_as.py ADDRESS '[["io.accelcal.Calibrator1.Wizard", "Start", "a{sv}", [{}]],
                                 ["get", "io.accelcal.Calibrator1.Wizard", "Owner"]]'

Each step gives {"error": NAME, "message": TEXT} or {"value": ...}; the
connection's unique name comes first.
"""

import json
import sys

import dbus

BUS_NAME = "io.accelcal.Calibrator1"
OBJECT_PATH = "/io/accelcal/Calibrator1"


def plain(value):
    if isinstance(value, (list, tuple, dbus.Array, dbus.Struct)):
        return [plain(v) for v in value]
    if isinstance(value, (dict, dbus.Dictionary)):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, dbus.Boolean):
        return bool(value)
    for kind in (int, float, str):
        if isinstance(value, kind):
            return kind(value)
    return str(value)


def main():
    connection = dbus.bus.BusConnection(sys.argv[1])
    proxy = connection.get_object(BUS_NAME, OBJECT_PATH, introspect=False)
    results = [{"name": str(connection.get_unique_name())}]
    for step in json.loads(sys.argv[2]):
        try:
            if step[0] == "get":
                value = proxy.Get(step[1], step[2], dbus_interface=dbus.PROPERTIES_IFACE)
            else:
                interface, method, signature, args = step
                value = proxy.get_dbus_method(method, interface)(*args, signature=signature)
            results.append({"value": plain(value)})
        except dbus.DBusException as e:
            results.append({"error": e.get_dbus_name(), "message": e.get_dbus_message()})
    print(json.dumps(results))


if __name__ == "__main__":
    main()
