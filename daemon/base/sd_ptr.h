// SPDX-License-Identifier: LGPL-2.1-or-later
#pragma once

#include <memory>

#include <systemd/sd-bus.h>
#include <systemd/sd-event.h>

/*
 * unique_ptr owners for sd-bus and sd-event objects, so that every early
 * return releases what it took.  The bus is flushed before it is closed so
 * that replies and signals queued just before shutdown still go out.
 */
namespace accel {

struct SdBusDeleter {
    void operator()(sd_bus* bus) const { sd_bus_flush_close_unref(bus); }
};
struct SdBusMessageDeleter {
    void operator()(sd_bus_message* message) const { sd_bus_message_unref(message); }
};
struct SdBusSlotDeleter {
    void operator()(sd_bus_slot* slot) const { sd_bus_slot_unref(slot); }
};
struct SdBusTrackDeleter {
    void operator()(sd_bus_track* track) const { sd_bus_track_unref(track); }
};
struct SdBusCredsDeleter {
    void operator()(sd_bus_creds* creds) const { sd_bus_creds_unref(creds); }
};
struct SdEventDeleter {
    void operator()(sd_event* event) const { sd_event_unref(event); }
};
struct SdEventSourceDeleter {
    // disable_unref: a source must never fire after its owner is gone.
    void operator()(sd_event_source* source) const { sd_event_source_disable_unref(source); }
};

using SdBusPtr = std::unique_ptr<sd_bus, SdBusDeleter>;
using SdBusMessagePtr = std::unique_ptr<sd_bus_message, SdBusMessageDeleter>;
using SdBusSlotPtr = std::unique_ptr<sd_bus_slot, SdBusSlotDeleter>;
using SdBusTrackPtr = std::unique_ptr<sd_bus_track, SdBusTrackDeleter>;
using SdBusCredsPtr = std::unique_ptr<sd_bus_creds, SdBusCredsDeleter>;
using SdEventPtr = std::unique_ptr<sd_event, SdEventDeleter>;
using SdEventSourcePtr = std::unique_ptr<sd_event_source, SdEventSourceDeleter>;

// A method call kept for a deferred reply, in a copyable handle (for
// std::function completions).
inline std::shared_ptr<sd_bus_message> holdMessage(sd_bus_message* message) {
    return std::shared_ptr<sd_bus_message>(sd_bus_message_ref(message), SdBusMessageDeleter{});
}

} // namespace accel
