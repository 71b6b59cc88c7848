#pragma once
// Reading a SensorSource on its own thread while the caller processes what was read: file reads,
// decompression and point decoding overlap the odometry instead of adding to it.
#include <cstddef>

#include "slict/io/sensor_source.hpp"

namespace slict::io {

/// Calls source.read() on a reader thread, which queues up to `capacity` events (at least 1) and waits
/// while the queue is full; `fn` runs on the calling thread, in the source's order. Stops when the source
/// ends, when `fn` returns false (the reader is told to stop and joined) or on the first error, of `fn` or
/// of the source, which is returned. Nothing is dropped: every event read before a stop was offered to fn
/// unless fn itself stopped first.
Status read_ahead(SensorSource& source, size_t capacity, const SensorEventCallback& fn);

}  // namespace slict::io
