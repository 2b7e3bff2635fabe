// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/bus_error.h"

#include <cerrno>

#include "api.h"

namespace accel {

int setBusError(sd_bus_error* error, const char* name, const std::string& message) {
    return sd_bus_error_set(error, name, message.c_str());
}

int setBusError(sd_bus_error* error, const Error& cause, const char* fallbackName) {
    const char* name = fallbackName;
    switch (-cause.code) {
    case EBUSY:
        name = api::kErrorBusy;
        break;
    case EACCES:
    case EPERM:
        name = api::kErrorNotAuthorized;
        break;
    case ENODEV:
        name = api::kErrorNoDevice;
        break;
    case EINVAL:
        name = api::kErrorInvalidArgs;
        break;
    default:
        break;
    }
    return setBusError(error, name, cause.message);
}

} // namespace accel
