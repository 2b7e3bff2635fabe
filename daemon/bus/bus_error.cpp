// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bus/bus_error.h"

#include "api.h"

namespace accel {

int setBusError(sd_bus_error* error, const char* name, const std::string& message) {
    return sd_bus_error_set(error, name, message.c_str());
}

const char* busErrorName(ErrorKind kind) {
    switch (kind) {
    case ErrorKind::InvalidArgs:
        return api::kErrorInvalidArgs;
    case ErrorKind::InvalidState:
        return api::kErrorInvalidState;
    case ErrorKind::Busy:
        return api::kErrorBusy;
    case ErrorKind::Rejected:
        return api::kErrorRejected;
    case ErrorKind::NoDevice:
        return api::kErrorNoDevice;
    case ErrorKind::NotAuthorized:
        return api::kErrorNotAuthorized;
    case ErrorKind::StoreFailed:
        return api::kErrorStoreFailed;
    case ErrorKind::Failed:
        break;
    }
    return SD_BUS_ERROR_FAILED;
}

int setBusError(sd_bus_error* error, const Error& cause) {
    return setBusError(error, busErrorName(cause.kind), cause.message);
}

int setBusError(sd_bus_error* error, ErrorKind kind, const std::string& message) {
    return setBusError(error, busErrorName(kind), message);
}

} // namespace accel
