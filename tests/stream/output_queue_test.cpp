// SPDX-License-Identifier: LGPL-2.1-or-later
#include <string>

#include <gtest/gtest.h>

#include "stream/output_queue.h"

namespace accel::stream {
namespace {

TEST(OutputQueue, KeepsOrderAcrossPartialWrites) {
    OutputQueue queue;
    queue.tail() += "hello ";
    queue.consume(2);
    queue.tail() += "world";
    EXPECT_EQ(queue.pending(), "llo world");
    queue.consume(queue.size());
    EXPECT_TRUE(queue.empty());
}

TEST(OutputQueue, MemoryStaysNearWhatIsPendingForAClientThatNeverCatchesUp) {
    OutputQueue queue;
    const std::string record(100, 'r');
    // Each round adds 40 records and the socket takes all but 150 bytes:
    // the queue is never empty, the way a slightly slow client behaves.
    for (int round = 0; round < 10000; ++round) {
        for (int i = 0; i < 40; ++i)
            queue.tail() += record;
        queue.consume(queue.size() - 150);
        EXPECT_LE(queue.capacity(), 64u * 1024) << "round " << round;
    }
    EXPECT_EQ(queue.size(), 150u);
}

TEST(OutputQueue, ReleasesABurstOnceDrained) {
    OutputQueue queue;
    queue.tail().append(1 << 20, 'x');
    queue.consume(queue.size());
    EXPECT_LE(queue.capacity(), 16u * 1024);
}

} // namespace
} // namespace accel::stream
